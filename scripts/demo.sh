#!/usr/bin/env bash
# The main job on the bundled sample: installs what it needs, builds, and runs what exists so far
# on examples/sample_masks/masks (a capsule figure moving through eight poses): the crucial points
# into out/demo/candidates.csv with a debug image per frame, then the Bayesian tracker into
# out/demo/track.csv with an overlay video (prior maps, outline, labels), then the vitruvian rig
# posed on the points by 3D inverse kinematics (one camera) and written as out/demo/clip.bvh and
# out/demo/clip.glb.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc 2>/dev/null || echo 2)" --target geomocap
mkdir -p out/demo
build/src/cli/geomocap features --masks examples/sample_masks/masks \
  --out out/demo/candidates.csv --debug-dir out/demo/debug "$@"
build/src/cli/geomocap track --masks examples/sample_masks/masks \
  --out out/demo/track.csv --overlay out/demo/track_overlay.avi --fps 8 "$@"
build/src/cli/geomocap track3d --front examples/sample_masks/masks \
  --out out/demo/points3d.csv --pose3d out/demo/joints3d.csv --bvh out/demo/clip.bvh \
  --glb out/demo/clip.glb --confidence out/demo/clip.confidence.csv --fps 8 "$@"
echo
echo "demo: candidates in out/demo/candidates.csv; debug images (geodesic map, f(p), g(p)) in out/demo/debug/"
echo "demo: head, hands and feet tracked in out/demo/track.csv; overlay video out/demo/track_overlay.avi"
echo "demo: the vitruvian rig posed on them (one camera) in out/demo/joints3d.csv and as a BVH clip out/demo/clip.bvh"
echo "      (Blender: File > Import > Motion Capture (.bvh), default settings), and as a GLB with a skinned body"
echo "      out/demo/clip.glb (any glTF viewer; Blender: File > Import > glTF 2.0); per-joint confidence in"
echo "      out/demo/clip.confidence.csv"
