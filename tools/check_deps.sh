#!/usr/bin/env bash
# Checks the dependency rules of docs/architecture.md ("Who may call whom") against the code:
# every `#include "maskctl/<area>/..."` in an area's headers and sources must be an allowed edge,
# and each third-party library may only be included by its one wrapper. Prints every violation
# with file and line, and exits 1 if there is one. Run by CI through tools/test.sh.
set -euo pipefail
cd "$(dirname "$0")/.."

# area -> the areas it may include (besides itself). Keep in step with docs/architecture.md.
declare -A allowed=(
  [core]=""
  [skeleton]="core"
  [features]="core skeleton"
  [data]="core skeleton features"
  [eval]="core skeleton"
  [model]="core skeleton features data eval"
  [scene]="core"
  [goals]="core skeleton scene"
  [render]="core skeleton eval scene goals"
  [control]="core skeleton features eval model goals scene"
  [evaluation]="core skeleton features data eval model goals scene render control"
  [cli]="core skeleton features data eval model scene goals render control evaluation"
)

# library -> an extended regex of the only files that may include it.
declare -A wrappers=(
  ['embree3/']='^src/scene/embree_scene\.cpp$'
  ['ceres/']='^src/[a-z]+/ceres/'
  ['CGAL/']='^src/[a-z]+/cgal/'
  ['OpenMesh/']='^src/scene/mesh_io\.cpp$'
  ['cairo']='^src/render/cairo/'
)

violations=0
for dir in include/maskctl/* src/*; do
  [ -d "$dir" ] || continue
  area=$(basename "$dir")
  if [ -z "${allowed[$area]+set}" ]; then
    echo "check_deps: $dir: area '$area' is not in the rules (add it to tools/check_deps.sh and docs/architecture.md)"
    violations=$((violations + 1))
    continue
  fi
  while IFS=: read -r file line text; do
    target=$(sed -E 's/.*"maskctl\/([a-z_]+)\/.*/\1/' <<<"$text")
    [ "$target" = "$area" ] && continue
    if ! grep -qw -- "$target" <<<"${allowed[$area]}"; then
      echo "check_deps: $file:$line: $area may not include $target ($text)"
      violations=$((violations + 1))
    fi
  done < <(grep -rnE '^[[:space:]]*#[[:space:]]*include[[:space:]]+"maskctl/[a-z_]+/' "$dir" || true)
done

for lib in "${!wrappers[@]}"; do
  while IFS=: read -r file line text; do
    if ! grep -qE -- "${wrappers[$lib]}" <<<"$file"; then
      echo "check_deps: $file:$line: only ${wrappers[$lib]} may include <$lib...> ($text)"
      violations=$((violations + 1))
    fi
  done < <(grep -rnE "^[[:space:]]*#[[:space:]]*include[[:space:]]+<$lib" include src tests bench 2>/dev/null \
             | grep -vE '^(tests|bench)/' || true)
done

if [ "$violations" -gt 0 ]; then
  echo "check_deps: $violations violation(s) of docs/architecture.md's rules"
  exit 1
fi
echo "check_deps: every include follows docs/architecture.md's rules"
