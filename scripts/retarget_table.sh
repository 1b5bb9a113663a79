#!/usr/bin/env bash
# The retargeting table of docs/ACCURACY.md: real clips from ../shared/data onto the rigged
# avatars there and onto our own rig, without and with foot locking.
#   scripts/retarget_table.sh [SHARED_DATA_DIR]   (default ../shared/data; needs build/ built)
set -euo pipefail
cd "$(dirname "$0")/.."
data="${1:-../shared/data}"
geomocap=build/src/cli/geomocap
[ -x "$geomocap" ] || { echo "retarget_table: build first (scripts/test.sh)" >&2; exit 1; }
[ -d "$data/mocap" ] || { echo "retarget_table: $data has no mocap/ (the third-party data)" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
# Our own rig as a target: the demo's BVH skeleton (the vitruvian rig, retarget names).
build/src/cli/geomocap track3d -q --front examples/sample_masks/masks --out "$out/p.csv" --bvh "$out/vitruvian.bvh" --fps 8
sources=("$data/mocap/cmu/cmu_02_01.bvh" "$data/mocap/bandai-namco/dataset-1_walk_normal_001.bvh"
         "$data/mocap/bandai-namco/dataset-1_kick_normal_001.bvh" "$data/avatars/ozz-proanimationbank/fbx/walk.fbx")
targets=("$data/avatars/khronos/CesiumMan/CesiumMan.glb" "$data/avatars/khronos/RiggedFigure/RiggedFigure.glb"
         "$data/avatars/robot-expressive/RobotExpressive.glb" "$data/mocap/cmu/cmu_01_01.bvh" "$out/vitruvian.bvh")
header=0
for s in "${sources[@]}"; do
  for t in "${targets[@]}"; do
    o="$out/o.glb"; [[ "$t" == *.bvh ]] && o="$out/o.bvh"
    for lock in "" "--foot-lock"; do
      rows=$("$geomocap" retarget -q --eval $lock --source "$s" --target "$t" --out "$o")
      if [ "$header" -eq 0 ]; then echo "$rows" | head -2 | sed 's/| target |/| target | foot lock |/; s/| --- | --- |/| --- | --- | --- |/'; header=1; fi
      label=no; [ -n "$lock" ] && label=yes
      echo "$rows" | tail -1 | sed "s/^\(| [^|]* | [^|]* |\)/\1 $label |/"
    done
  done
done
