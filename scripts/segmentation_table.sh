#!/usr/bin/env bash
# Segmentation accuracy on the colour benchmark renders (bench/segmentation/) and its downstream
# effect: for every sequence's front view and every method, the masks' IoU and boundary F against
# the perfect ones, and the Bayesian tracker's average error rate on those masks against the
# same on the perfect masks (thesis Table 3.3's automatic vs manual segmentation).
#   scripts/segmentation_table.sh OUT_DIR   (after: geomocap batch synth --manifest bench/segmentation --out OUT_DIR)
set -euo pipefail
out=${1:?usage: scripts/segmentation_table.sh OUT_DIR}
cli=${GEOMOCAP:-build/src/cli/geomocap}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

track_error() {  # masks_dir view_dir profile -> average error rate % (over the labels the profile has)
  local labels=all
  [ "$3" = wheelchair ] && labels=head,left_hand,right_hand
  "$cli" track -q --masks "$1" --profile "$3" --out "$work/t.csv"
  "$cli" eval -q --truth "$2" --track "$work/t.csv" --labels "$labels" | awk -F'|' '/\*\*average\*\*/ { gsub(/[* ]/, "", $5); print $5 }'
}
scores() {  # masks_dir view_dir -> "iou | min | bf"
  "$cli" eval --truth "$2" --masks "$1" | awk -F'|' 'NR == 3 { gsub(/ /, "", $4); gsub(/ /, "", $5); gsub(/ /, "", $6); print $4 " | " $5 " | " $6 }'
}

echo "| sequence | method | mean IoU | min IoU | boundary F | track error % | track error % on perfect masks |"
echo "| --- | --- | ---: | ---: | ---: | ---: | ---: |"
for dir in "$out"/*/; do
  name=$(basename "$dir")
  view="$dir/front"
  [ -f "$view/video.avi" ] || continue
  profile=biped_standing
  case "$name" in *wheelchair*) profile=wheelchair ;; esac
  truth_masks="$view/masks"
  [ -d "$view/clean" ] && truth_masks="$view/clean"
  perfect=$(track_error "$truth_masks" "$view" "$profile")
  for method in wht "wht --no-shadow-suppression" naive mog2 knn; do
    rm -rf "$work/m"
    # shellcheck disable=SC2086
    "$cli" segment -q --input "$view/video.avi" --background "$view/background.png" --method ${method%% *} \
      $( [ "$method" != "${method%% *}" ] && echo "${method#* }" ) --out "$work/m"
    echo "| $name | $method | $(scores "$work/m" "$view") | $(track_error "$work/m" "$view" "$profile") | $perfect |"
  done
done
