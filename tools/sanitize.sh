#!/usr/bin/env bash
# Sanitizer builds (issue 8), gcc.
#   tools/sanitize.sh [asan|asan-all|tsan|all] [--record]
#   asan: AddressSanitizer + UndefinedBehaviorSanitizer, every test that does not need libtorch
#         (readers, features, data pipeline, geometry, goal specs).
#   asan-all: the same over the whole suite, libtorch included: our code is instrumented, the
#         prebuilt libtorch is not (ASan still sees our reads and writes of its tensors' memory).
#   tsan: ThreadSanitizer over the threaded parts: SDF bake, height maps, data build.
# --record writes bench/results/sanitizers_<mode>.md and .json with the outcome (the hand-written
# table in bench/results/sanitizers.md links them).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
mode=${1:-asan}
record=0
[ "${2:-}" = "--record" ] && record=1
results=()
run_asan() {  # $1: build folder, $2: ON to include libtorch
  local b=$root/$1 torch=$2
  cmake -S "$root" -B "$b" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMASKCTL_SANITIZE=ON \
    -DMASKCTL_WITH_TORCH="$torch" -DMASKCTL_BUILD_BENCH=OFF >/dev/null
  ninja -C "$b"
  local started=$(date +%s)
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:suppressions=$root/tests/asan.supp LSAN_OPTIONS=suppressions=$root/tests/lsan.supp \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ctest --test-dir "$b" --output-on-failure -j2
  local scope="without libtorch"
  [ "$torch" = ON ] && scope="whole suite, libtorch included"
  results+=("asan+ubsan ($scope): $(ctest --test-dir "$b" -N | tail -1 | sed 's/Total Tests: //') tests passed in $(( $(date +%s) - started )) s, no sanitizer report")
}
run_tsan() {
  local b=$root/build-tsan
  cmake -S "$root" -B "$b" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMASKCTL_WITH_TORCH=OFF -DMASKCTL_BUILD_BENCH=OFF \
    -DCMAKE_CXX_FLAGS="-fsanitize=thread -fno-omit-frame-pointer" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread" >/dev/null
  ninja -C "$b" test_geometry test_base
  # Sdf.*: the multi-threaded bake (EDT, sign) and height maps; DatasetBuild.*: data build's workers.
  local filter='Sdf.*:DatasetBuild.*'
  local supp=suppressions=$root/tests/tsan.supp
  TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:$supp "$b/tests/test_geometry" --gtest_filter="$filter"
  TSAN_OPTIONS=halt_on_error=1:$supp "$b/tests/test_base" --gtest_filter="$filter"
  results+=("tsan: test_geometry and test_base filtered to $filter clean (suppressions: tests/tsan.supp, reports inside uninstrumented Embree/TBB only)")
}
case "$mode" in
  asan) run_asan build-asan OFF ;;
  asan-all) run_asan build-asan-all ON ;;
  tsan) run_tsan ;;
  all) run_asan build-asan-all ON; run_tsan ;;
  *) echo "usage: tools/sanitize.sh [asan|asan-all|tsan|all] [--record]"; exit 2 ;;
esac
if [ $record = 1 ]; then
  out=$root/bench/results/sanitizers_$mode
  when=$(date -u +%Y-%m-%dT%H:%MZ)
  compiler=$(gcc --version | head -1)
  {
    echo "# Sanitizer run: $mode"
    echo
    echo "Command: \`tools/sanitize.sh $mode --record\`, $when, $(nproc) cores, $compiler, commit $(git -C "$root" rev-parse --short HEAD)"
    echo
    for r in "${results[@]}"; do echo "- $r"; done
  } > "$out.md.tmp"
  printf '%s\n' "${results[@]}" | python3 -c 'import json,sys; print(json.dumps({"mode": sys.argv[1], "when": sys.argv[2], "compiler": sys.argv[3], "results": [l.rstrip("\n") for l in sys.stdin if l.strip()]}, indent=2))' \
    "$mode" "$when" "$compiler" > "$out.json.tmp"
  mv "$out.md.tmp" "$out.md"
  mv "$out.json.tmp" "$out.json"
fi
