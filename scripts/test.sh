#!/usr/bin/env bash
# Builds geomocap and runs the whole test suite. Installs what it needs first (scripts/setup.sh).
#   scripts/test.sh              Release build in build/, then ctest
#   scripts/test.sh --sanitize   the same with AddressSanitizer + UndefinedBehaviorSanitizer in build-sanitize/
set -euo pipefail
cd "$(dirname "$0")/.."

sanitize=0
for arg in "$@"; do
  case "$arg" in
    --sanitize) sanitize=1 ;;
    *) echo "usage: scripts/test.sh [--sanitize]" >&2; exit 2 ;;
  esac
done

scripts/setup.sh
jobs=$(nproc 2>/dev/null || echo 2)
if [ "$sanitize" -eq 1 ]; then
  cmake --preset sanitize
  cmake --build --preset sanitize -j "$jobs"
  ctest --preset sanitize -j "$jobs"
else
  # GEOMOCAP_WERROR=ON (CI sets it): warnings in our own targets fail the build.
  cmake --preset release ${GEOMOCAP_WERROR:+-DGEOMOCAP_WERROR=$GEOMOCAP_WERROR}
  cmake --build --preset release -j "$jobs"
  ctest --preset release -j "$jobs"
fi
