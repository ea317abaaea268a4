#!/usr/bin/env bash
# clang-tidy over the project's own sources with the checked-in .clang-tidy. Uses the compile
# database of a build without libtorch (fast, and what CI builds): base, geometry, CGAL parts.
#   tools/tidy.sh [FILE...]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
b=$root/build-tidy
cmake -S "$root" -B "$b" -G Ninja -DMASKCTL_WITH_TORCH=OFF -DMASKCTL_BUILD_BENCH=OFF -DMASKCTL_UNITY_BUILD=OFF >/dev/null
ninja -C "$b" generated/bandai_map.cpp >/dev/null 2>&1 || true
files=("$@")
if [ ${#files[@]} -eq 0 ]; then
  mapfile -t files < <(cd "$root" && ls src/core/*.cpp src/skeleton/*.cpp src/features/humanml3d.cpp src/features/recover_cpu.cpp \
    src/data/*.cpp src/eval/*.cpp src/scene/*.cpp src/scene/cgal/*.cpp src/goals/goal_spec.cpp src/goals/cgal/*.cpp \
    src/goals/route_planner.cpp src/goals/ceres/*.cpp src/render/*.cpp src/render/cairo/*.cpp)
fi
cd "$root"
set +e
out=$(printf '%s\n' "${files[@]}" | xargs -P "$(nproc)" -n 4 clang-tidy -p "$b" --quiet 2>&1)
rc=$?
set -e
echo "$out" | grep -v "warnings generated" || true
if [ $rc -eq 0 ]; then echo "tidy: ${#files[@]} files clean"; else echo "tidy: findings above"; exit 1; fi
