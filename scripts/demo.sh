#!/usr/bin/env bash
# The main job on the bundled sample: installs what it needs, builds, and extracts the crucial
# points of examples/sample_masks/masks (a capsule figure moving through eight poses) into
# out/demo/: candidates.csv and one debug image per frame.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc 2>/dev/null || echo 2)" --target geomocap
mkdir -p out/demo
build/src/cli/geomocap features --masks examples/sample_masks/masks \
  --out out/demo/candidates.csv --debug-dir out/demo/debug "$@"
echo
echo "demo: candidates in out/demo/candidates.csv; debug images (geodesic map, f(p), g(p)) in out/demo/debug/"
