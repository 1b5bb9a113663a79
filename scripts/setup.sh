#!/usr/bin/env bash
# Installs every Debian package geomocap needs to build, test and run its demo (chromium: the
# clip viewer's test in a headless browser; clang and its runtime: the libFuzzer targets;
# valgrind: the command line's end-to-end memory check), and the npm packages of the glTF checks and the
# viewer's bundle and browser test in tests/js.
# Idempotent: packages already present are skipped, so a second run does nothing.
# Usage: scripts/setup.sh [--full]   (--full adds the optional heavy checks' tools: Blender, whose
#        own importers the test suite then checks our BVH and GLB files with)
set -euo pipefail

full=0
for arg in "$@"; do
  case "$arg" in
    --full) full=1 ;;
    *) echo "usage: scripts/setup.sh [--full]" >&2; exit 2 ;;
  esac
done

packages=(
  build-essential cmake ninja-build pkg-config git
  libopencv-dev libeigen3-dev libceres-dev libassimp-dev libtinygltf-dev
  nlohmann-json3-dev libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev
  libxxhash-dev libcpp-httplib-dev libboost-dev liblo-dev
  ffmpeg
  chromium
  clang libclang-rt-14-dev valgrind
)
# Blender's glTF importer needs numpy, which Debian only recommends.
if [ "$full" -eq 1 ]; then packages+=(blender python3-numpy); fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
apt_updated=0
apt_install() {
  if [ "$apt_updated" -eq 0 ]; then $SUDO apt-get update -qq; apt_updated=1; fi
  $SUDO apt-get install -y -qq --no-install-recommends "$@"
}

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages already installed"
else
  echo "setup: installing ${missing[*]}"
  apt_install "${missing[@]}"
fi

# The glTF checks by third-party readers (tests/js) run on node. Looked up by
# command rather than by dpkg: a node from elsewhere (e.g. nodesource) will do.
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  echo "setup: installing nodejs npm"
  apt_install nodejs npm
fi

# npm ci installs exactly package-lock.json's versions; it runs again only when
# the lock file is newer than the last install. npm writes node_modules/.package-lock.json
# once the packages are in place, so an install that was interrupted is redone.
js_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/tests/js"
if [ -f "$js_dir/node_modules/.package-lock.json" ] \
   && [ ! "$js_dir/package-lock.json" -nt "$js_dir/node_modules/.package-lock.json" ]; then
  echo "setup: tests/js npm packages already installed"
else
  echo "setup: installing tests/js npm packages (npm ci)"
  (cd "$js_dir" && npm ci --no-audit --no-fund --loglevel=error)
fi
echo "setup: done"
