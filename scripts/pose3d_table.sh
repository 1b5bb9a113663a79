#!/usr/bin/env bash
# 3D pose accuracy of the vitruvian rig (inverse kinematics on 3D crucial points, thesis 4.1-4.2)
# on the rendered sequences that have both views: for each, the rig posed from the true
# extremities and from our tracked points, from two views and from the front camera alone;
# median / 90th percentile errors against the rendered body's true joints, elbow and knee
# flexion errors, frames outside the joint limits, IK time per frame.
#   scripts/pose3d_table.sh OUT_DIR [eval options...]
#   (after: geomocap batch synth --manifest bench/sequences bench/sequences_3d --out OUT_DIR)
set -euo pipefail
out=${1:?usage: scripts/pose3d_table.sh OUT_DIR [eval options]}
shift
cli=${GEOMOCAP:-build/src/cli/geomocap}

row() {  # report -> "ends | wrists/ankles | elbows/knees | elbow flex | knee flex | outside | ms"
  awk -F'|' '
    /frames with a joint outside/ { match($0, /; [0-9]+ frames with/); outside = substr($0, RSTART + 2, RLENGTH - 14)
                                    match($0, /IK [0-9.]+ ms/); ms = substr($0, RSTART + 3, RLENGTH - 6) }
    /^\| (extremity|wrists|elbows|elbow|knee)/ { gsub(/ (cm|deg) /, " ", $4); gsub(/ (cm|deg) /, " ", $5); gsub(/ /, "", $4); gsub(/ /, "", $5)
                                                 cells = cells " | " $4 " / " $5 }
    END { print substr(cells, 4) " | " outside " | " ms }' <<<"$1"
}

echo "| sequence | input | cameras | extremity ends cm | wrists, ankles cm | elbows, knees cm | elbow flexion deg | knee flexion deg | frames outside limits | IK ms/frame |"
echo "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
for dir in "$out"/*/; do
  name=$(basename "$dir")
  [ -f "$dir/front/truth.json" ] && [ -f "$dir/side/truth.json" ] || continue
  for input in truth track; do
    for cameras in two one; do
      side=()
      [ "$cameras" = two ] && side=(--track3d "$dir/side")
      report=$("$cli" eval --truth "$dir/front" "${side[@]}" --pose3d "$input" "$@")
      echo "| $name | $input | $cameras | $(row "$report") |"
    done
  done
done
