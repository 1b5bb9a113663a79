#!/usr/bin/env bash
# Coverage-guided fuzzing of every reader with libFuzzer (clang, ASan + UBSan): builds the
# "fuzz" preset into build-fuzz/, runs each target of tests/fuzz from its seed corpora, and
# prints one Markdown row per target (the table in docs/ROBUSTNESS.md).
#
#   scripts/fuzz.sh [--runs N] [--time SECONDS] [--jobs J] [TARGET...]
#
#   --runs N        executions per target (default 1000000)
#   --time SECONDS  stop a target after this long even if N is not reached (default: no limit)
#   --jobs J        targets run side by side (default 1; each uses one core)
#   --no-build      run the targets as built (build-fuzz/ must hold them)
#   TARGET          bvh, rig_json, limits_json, bone_map_json, profile_json, csv, mask,
#                   mask_image, gltf (default: all)
#
# Each target's corpus grows in build-fuzz/corpus/<target>/ (seeded from the committed seeds,
# the regressions and, when present, ../shared/data). A crash stops that target and leaves the
# input in build-fuzz/artifacts/; copy it to tests/fuzz/regressions/<target>/ with the fix.
# Exit status: 0 when no target found anything.
set -euo pipefail
cd "$(dirname "$0")/.."

runs=1000000
max_time=0
jobs=1
build=1
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --runs) runs="$2"; shift 2 ;;
    --time) max_time="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --no-build) build=0; shift ;;
    -h|--help) sed -n '2,19p' "$0"; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done

all=(bvh rig_json limits_json bone_map_json profile_json csv mask mask_image gltf)
if [ ${#targets[@]} -eq 0 ]; then targets=("${all[@]}"); fi
if [ "$build" -eq 1 ]; then
  scripts/setup.sh >/dev/null
  cmake --preset fuzz >/dev/null
  build_targets=()
  for t in "${targets[@]}"; do build_targets+=("fuzz_$t"); done
  cmake --build --preset fuzz -j "$(nproc)" --target "${build_targets[@]}"
fi

out=build-fuzz
mkdir -p "$out/artifacts" "$out/logs"

run_target() {
  local t="$1" exe="$out/tests/fuzz/fuzz_$1" info="$out/tests/fuzz/fuzz_$1.corpora"
  local corpora shared dict max_len
  corpora=$(sed -n 's/^corpora=//p' "$info" | tr ';' ' ')
  shared=$(sed -n 's/^shared=//p' "$info" | tr ';' ' ')
  dict=$(sed -n 's/^dict=//p' "$info")
  max_len=$(sed -n 's/^max_len=//p' "$info")
  local work="$out/corpus/$t"
  mkdir -p "$work"
  local seeds=()
  # libFuzzer takes folders: a seed given as a file is copied into the working corpus.
  for c in $corpora $shared; do
    if [ -d "$c" ]; then seeds+=("$c"); elif [ -f "$c" ]; then cp "$c" "$work/"; fi
  done
  local args=(-runs="$runs" -max_len="$max_len" -print_final_stats=1 -rss_limit_mb=4096
              -artifact_prefix="$out/artifacts/$t-" -timeout=30)
  [ "$max_time" != 0 ] && args+=(-max_total_time="$max_time")
  [ -n "$dict" ] && args+=(-dict="$dict")
  # The first folder receives the inputs that add coverage; the others are read only.
  ASAN_OPTIONS="detect_leaks=1:abort_on_error=1" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
    "$exe" "${args[@]}" "$work" "${seeds[@]}" >"$out/logs/$t.log" 2>&1
}

failed=0
pids=()
names=()
for t in "${targets[@]}"; do
  run_target "$t" & pids+=($!); names+=("$t")
  while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do sleep 1; done
done
status=()
for i in "${!pids[@]}"; do
  if wait "${pids[$i]}"; then status+=(ok); else status+=(FAILED); failed=1; fi
done

echo
echo "| target | executions | seconds | executions/s | coverage (edges) | corpus | result |"
echo "| --- | ---: | ---: | ---: | ---: | ---: | --- |"
for i in "${!names[@]}"; do
  t="${names[$i]}"; log="$out/logs/$t.log"
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  secs=$(sed -n 's/^Done [0-9]* runs in \([0-9]*\) second.*/\1/p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  corp=$(grep -o 'corp: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  rate="-"; [ -n "$secs" ] && [ "${secs:-0}" -gt 0 ] && rate=$(( ${execs:-0} / secs ))
  echo "| $t | ${execs:--} | ${secs:--} | $rate | ${cov:--} | ${corp:--} | ${status[$i]} |"
  [ "${status[$i]}" = ok ] || echo "  $t: see $log and $out/artifacts/$t-*" >&2
done
exit "$failed"
