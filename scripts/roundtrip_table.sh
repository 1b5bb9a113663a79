#!/usr/bin/env bash
# The capture round-trip table of docs/ACCURACY.md: motions rendered to synthetic colour video
# (our procedural ones, and real mocap clips from ../shared/data when present), captured back
# with `geomocap capture`'s chain, one view and two views, and compared with the truth.
#   scripts/roundtrip_table.sh [SHARED_DATA_DIR] [--size WxH] [--max-frames N]
# (default ../shared/data, 320x240, 150 frames; needs build/ built)
set -euo pipefail
cd "$(dirname "$0")/.."
data="../shared/data"
size=320x240
max_frames=150
while [ $# -gt 0 ]; do
  case "$1" in
    --size) size="$2"; shift 2 ;;
    --max-frames) max_frames="$2"; shift 2 ;;
    -*) echo "usage: scripts/roundtrip_table.sh [SHARED_DATA_DIR] [--size WxH] [--max-frames N]" >&2; exit 2 ;;
    *) data="$1"; shift ;;
  esac
done
geomocap="${GEOMOCAP:-build/src/cli/geomocap}"  # another build of the CLI may be named
[ -x "$geomocap" ] || { echo "roundtrip_table: build first (scripts/test.sh)" >&2; exit 1; }
sources=("--motion jumping_jacks" "--motion walk" "--motion wave" "--motion dodge")
if [ -d "$data/mocap" ]; then
  sources+=("--bvh $data/mocap/cmu/cmu_02_01.bvh --map rigs/maps/cmu.json"
            "--bvh $data/mocap/cmu/cmu_05_06.bvh --map rigs/maps/cmu.json"
            "--bvh $data/mocap/bandai-namco/dataset-1_walk_normal_001.bvh --map rigs/maps/bandai_namco.json"
            "--bvh $data/mocap/bandai-namco/dataset-1_kick_normal_001.bvh --map rigs/maps/bandai_namco.json")
else
  echo "roundtrip_table: $data has no mocap/: procedural motions only" >&2
fi
printf '| motion | views | 2D end effectors, %% height (median / p90) | 3D end effectors, cm | 3D elbows and knees, cm | skating share: truth / no lock / lock | slide per contact, cm: truth / no lock / lock | capture fps |\n'
printf '| --- | --- | --- | --- | --- | --- | --- | --- |\n'
for s in "${sources[@]}"; do
  for views in "" "--side"; do
    # shellcheck disable=SC2086
    json=$("$geomocap" roundtrip $s $views --size "$size" --max-frames "$max_frames" --format json)
    node -e '
      const r = JSON.parse(process.argv[1]);
      const row = (i) => `${r.rows[i].median.toFixed(1)} / ${r.rows[i].p90.toFixed(1)}`;
      const f = r.foot_skating;
      const name = r.title.replace(/, (one|two) views?$/, "");
      console.log(`| ${name} | ${r.views} | ${row(0)} | ${row(1)} | ${row(2)} | ` +
        `${f.truth.skating_share.toFixed(2)} / ${f.unlocked.skating_share.toFixed(2)} / ${f.locked.skating_share.toFixed(2)} | ` +
        `${f.truth.slide_per_contact_cm.toFixed(1)} / ${f.unlocked.slide_per_contact_cm.toFixed(1)} / ${f.locked.slide_per_contact_cm.toFixed(1)} | ` +
        `${r.capture_fps.toFixed(0)} |`);' "$json"
  done
done
