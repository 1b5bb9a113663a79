#!/usr/bin/env bash
# Segmentation accuracy on a rendered colour suite (bench/segmentation_hard/ or bench/segmentation/)
# and its downstream effect. For every rendered view with a video and every segmentation method,
# against the view's perfect masks and truth.json (geomocap eval --masks):
#   tips inside %   the visible extremity tips (head, hands, feet) with a mask pixel within 3 px
#   mean IoU, p5 IoU (the 5th-percentile frame), boundary F (2 px)
#   track error %   the Bayesian tracker's average error rate on those masks, beside the same on
#                   the perfect masks (thesis Table 3.3's automatic vs manual segmentation)
# plus a reference row, "plate difference": the largest channel difference from the plate above
# 30 grey levels and a 3x3 opening (geomocap eval --plate-difference), and a summary per method.
# Tips inside is a recall: a mask that swallows the shadow and half the room keeps every tip.
# Read it with IoU and boundary F, which fall when a mask grows past the person.
#
#   scripts/segmentation_table.sh SUITE_OUT
#     (after: geomocap batch synth --manifest bench/segmentation_hard --out SUITE_OUT)
#
# Methods: every value `geomocap segment --help` lists for --method, so a method the segmenter
# gains appears here by itself. METHODS overrides the list: entries separated by ';', each a
# method and optional flags, e.g. METHODS='wht; wht --no-shadow-suppression; mog2'.
# GEOMOCAP names the binary (default build/src/cli/geomocap).
set -euo pipefail
out=${1:?usage: scripts/segmentation_table.sh SUITE_OUT}
cli=${GEOMOCAP:-build/src/cli/geomocap}
[ -d "$out" ] || { echo "segmentation_table: '$out' is not a folder" >&2; exit 2; }
if [ -n "${METHODS:-}" ]; then
  methods=$METHODS
else
  help=$("$cli" segment --help) || { echo "segmentation_table: '$cli segment --help' failed (set GEOMOCAP)" >&2; exit 2; }
  methods=$(echo "$help" | sed -n 's/.*--method [A-Z]*:{\([^}]*\)}.*/\1/p' | tr ',' ';')
  [ -n "$methods" ] || { echo "segmentation_table: no method list in 'geomocap segment --help'; set METHODS" >&2; exit 2; }
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
summary="$work/summary.tsv"
: > "$summary"

track_error() {  # masks_dir view_dir profile -> average error rate % (over the labels the profile has)
  local labels=all
  [ "$3" = wheelchair ] && labels=head,left_hand,right_hand
  "$cli" track -q --masks "$1" --profile "$3" --out "$work/t.csv" 2> "$work/err" || { cat "$work/err" >&2; exit 1; }
  "$cli" eval -q --truth "$2" --track "$work/t.csv" --labels "$labels" | awk -F'|' '/\*\*average\*\*/ { gsub(/[* ]/, "", $5); print $5 }'
}
scores() {  # masks_dir view_dir -> "tips | mean IoU | p5 IoU | boundary F" (eval --masks' first table)
  "$cli" eval -q --truth "$2" --masks "$1" |
    awk -F'|' 'NR == 3 { for (k = 4; k <= 8; ++k) gsub(/ /, "", $k); print $4 " | " $5 " | " $6 " | " $8 }'
}
row() {  # name view method scores track perfect
  echo "| $1 | $2 | $3 | $4 | $5 | $6 |"
  printf '%s\t%s\t%s\n' "$3" "$4" "$5" >> "$summary"
}

echo "| sequence | view | method | tips inside % | mean IoU | p5 IoU | boundary F | track error % | track error % on perfect masks |"
echo "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |"
for dir in "$out"/*/; do
  name=$(basename "$dir")
  [ -f "$dir/sequence.json" ] || continue  # not rendered, or interrupted
  profile=biped_standing
  case "$name" in *wheelchair*) profile=wheelchair ;; esac
  for view in "$dir"*/; do
    view=${view%/}
    video=""
    for v in "$view/video.avi" "$view/video.mp4" "$view/video.mkv"; do [ -f "$v" ] && { video=$v; break; }; done
    [ -n "$video" ] && [ -f "$view/background.png" ] || continue
    perfect_masks="$view/masks"
    [ -d "$view/clean" ] && perfect_masks="$view/clean"
    perfect=$(track_error "$perfect_masks" "$view" "$profile")
    IFS=';' read -ra entries <<< "$methods"
    for entry in "${entries[@]}"; do
      entry=$(echo "$entry" | sed 's/^ *//; s/ *$//')
      [ -n "$entry" ] || continue
      method=${entry%% *}
      flags=""
      [ "$entry" != "$method" ] && flags=${entry#* }
      rm -rf "$work/m"
      # FFmpeg's decoder notes (OpenCV's MJPEG writer ends a few frames' last block oddly; the
      # pixels decode right) would drown the table: shown only when the run fails.
      # shellcheck disable=SC2086
      "$cli" segment -q --input "$video" --background "$view/background.png" --method "$method" $flags --out "$work/m" \
        2> "$work/err" || { cat "$work/err" >&2; exit 1; }
      # Assignments, not arguments, so that a failing command stops the script (set -e).
      s=$(scores "$work/m" "$view")
      t=$(track_error "$work/m" "$view" "$profile")
      row "$name" "$(basename "$view")" "$entry" "$s" "$t" "$perfect"
    done
    rm -rf "$work/m"
    "$cli" eval -q --truth "$view" --plate-difference "$work/m" > /dev/null 2> "$work/err" || { cat "$work/err" >&2; exit 1; }
    s=$(scores "$work/m" "$view")
    t=$(track_error "$work/m" "$view" "$profile")
    row "$name" "$(basename "$view")" "plate difference" "$s" "$t" "$perfect"
  done
done

# Per method, the mean over every view of each column ("-" cells are left out).
echo
echo "| method | views | tips inside % | mean IoU | p5 IoU | boundary F | track error % |"
echo "| --- | ---: | ---: | ---: | ---: | ---: | ---: |"
awk -F'\t' '
  { m = $1; if (!(m in n)) order[++count] = m; n[m]++
    split($2, s, / \| /); for (k = 1; k <= 4; ++k) if (s[k] != "-") { sum[m, k] += s[k]; cnt[m, k]++ }
    if ($3 != "-" && $3 != "") { sum[m, 5] += $3; cnt[m, 5]++ } }
  END { for (i = 1; i <= count; ++i) { m = order[i]; line = "| " m " | " n[m]
          for (k = 1; k <= 5; ++k) line = line " | " (cnt[m, k] ? sprintf(k == 1 || k == 5 ? "%.1f" : "%.3f", sum[m, k] / cnt[m, k]) : "-")
          print line " |" } }' "$summary"
