#!/usr/bin/env bash
# Sanitizer builds (issue 8). Without libtorch (its prebuilt library is not instrumented), so they
# cover the readers, the features, the data pipeline, the geometry and the goal specs.
#   tools/sanitize.sh [asan|tsan|all] [--record]
#   asan: AddressSanitizer + UndefinedBehaviorSanitizer, every non-torch test.
#   tsan: ThreadSanitizer over the threaded parts: SDF bake, height maps, data build.
# --record writes bench/results/sanitizers.md with the outcome.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
mode=${1:-asan}
record=0
[ "${2:-}" = "--record" ] && record=1
results=()
run_asan() {
  local b=$root/build-asan
  cmake -S "$root" -B "$b" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMASKCTL_SANITIZE=ON \
    -DMASKCTL_WITH_TORCH=OFF -DMASKCTL_BUILD_BENCH=OFF >/dev/null
  ninja -C "$b"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir "$b" --output-on-failure -j2
  results+=("asan+ubsan: $(ctest --test-dir "$b" -N | tail -1) passed")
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
  asan) run_asan ;;
  tsan) run_tsan ;;
  all) run_asan; run_tsan ;;
  *) echo "usage: tools/sanitize.sh [asan|tsan|all] [--record]"; exit 2 ;;
esac
if [ $record = 1 ]; then
  {
    echo "# Sanitizer runs"
    echo
    echo "Command: \`tools/sanitize.sh $mode --record\`, $(date -u +%Y-%m-%d), $(nproc) cores, $(gcc --version | head -1)"
    echo
    for r in "${results[@]}"; do echo "- $r"; done
  } > "$root/bench/results/.sanitizers.md.tmp"
  mv "$root/bench/results/.sanitizers.md.tmp" "$root/bench/results/sanitizers.md"
fi
