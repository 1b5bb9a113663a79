#!/usr/bin/env bash
# docs/ARCHITECTURE.md's module table kept true: every module's sources and headers include only
# the modules (and OpenCV, tinygltf, assimp, Ceres) its row's "depends on" column names, public
# or private. Exits 1 naming each file and include that breaks its row, or a module folder that
# has no row.
#   tests/architecture/check_includes.sh [SOURCE_DIR]
set -euo pipefail
root=${1:-$(cd "$(dirname "$0")/../.." && pwd)}
doc="$root/docs/ARCHITECTURE.md"

# module -> the words of its "depends on" cell (commas and parentheses dropped).
declare -A deps
while IFS='|' read -r _ name depends _; do
  name=$(echo "$name" | sed -E 's/^ *`([a-z_]+)`.*/\1/')
  deps[$name]=$(echo "$depends" | tr ',()' '   ')
done < <(sed -n '/^## Modules and dependency direction/,/^## /p' "$doc" | grep -E '^\| `[a-z_]+`')
[ ${#deps[@]} -gt 10 ] || { echo "$doc: no module table found"; exit 1; }

names() { printf ' %s ' ${deps[$1]}; }
fail=0
check_dir() {  # folder, module
  local dir=$1 module=$2
  [ -d "$dir" ] || return 0
  if [ -z "${deps[$module]+x}" ]; then
    echo "${dir#$root/}: module '$module' has no row in docs/ARCHITECTURE.md"; fail=1; return
  fi
  local allowed; allowed=$(names "$module")
  [[ "$allowed" == *" all "* ]] && return 0
  while IFS=: read -r file line text; do
    local dep='' want=''
    if [[ "$text" =~ \"geomocap/([a-z_]+)/ ]]; then
      dep=${BASH_REMATCH[1]}
      [ "$dep" = "$module" ] && continue
      if [ "$dep" = exporters ]; then
        [[ "$module" == export_* || "$allowed" == *" export_"* || "$allowed" == *" exporters "* ]] && continue
      else
        [[ "$allowed" == *" $dep "* ]] && continue
      fi
      want=$dep
    elif [[ "$text" =~ \<opencv2/ ]]; then [[ "$allowed" == *" OpenCV "* ]] && continue; want=OpenCV
    elif [[ "$text" =~ \<tiny_gltf ]]; then [[ "$allowed" == *" tinygltf "* ]] && continue; want=tinygltf
    elif [[ "$text" =~ \<assimp/ ]]; then [[ "$allowed" == *" assimp "* ]] && continue; want=assimp
    elif [[ "$text" =~ \<ceres/ ]]; then [[ "$allowed" == *" Ceres "* ]] && continue; want=Ceres
    else continue
    fi
    echo "${file#$root/}:$line: $module includes $want, which its row in docs/ARCHITECTURE.md does not name"
    fail=1
  done < <(grep -rnE '^\s*#\s*include\s*[<"](geomocap/|opencv2/|tiny_gltf|assimp/|ceres/)' "$dir" --include='*.h' --include='*.cc' || true)
}

for d in "$root"/src/*/ "$root"/include/geomocap/*/; do
  m=$(basename "$d")
  [ "$m" = cli ] && continue  # the command sees every stage ("all"); cli_common is checked by the build
  [ "$m" = exporters ] && m=export_common  # the exporters' shared header folder
  check_dir "${d%/}" "$m"
done
for d in "$root"/exporters/*/; do check_dir "${d%/}" "export_$(basename "$d")"; done
[ "$fail" -eq 0 ] && echo "module includes match docs/ARCHITECTURE.md (${#deps[@]} rows)"
exit "$fail"
