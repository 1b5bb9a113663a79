#!/usr/bin/env bash
# run_valgrind.sh SUPPRESSIONS COMMAND ARGS...: COMMAND under Valgrind's memcheck; fails on any
# memory error or definite leak. Skips (exit 77, with the reason) when Valgrind cannot run the
# program at all on this machine: an instruction that system libraries execute at load time
# (RDTSCP in libhwy, seen on a virtual machine) is unknown to Valgrind 3.19, which then stops
# before our code runs.
set -uo pipefail
supp="$1"; shift
log=$(mktemp)
trap 'rm -f "$log"' EXIT
valgrind --error-exitcode=99 --leak-check=full --show-leak-kinds=definite --errors-for-leak-kinds=definite \
  --suppressions="$supp" --log-file="$log" "$@"
status=$?
if grep -qE "unhandled instruction bytes|nrecognised instruction" "$log"; then
  echo "SKIPPED: valgrind cannot decode an instruction of this machine's libraries:"
  grep -m1 -E "unhandled instruction bytes|nrecognised instruction" "$log"
  exit 77
fi
cat "$log"
if [ "$status" -ne 0 ]; then echo "memcheck failed (exit $status)"; exit 1; fi
echo "memcheck clean"
