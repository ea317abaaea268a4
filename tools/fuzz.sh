#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) and runs each for N seconds on the seed
# corpora in tests/corpus/ (plus, at run time only, the real BVH sample clips from
# $MASKCTL_DATA, never committed). A crash, leak, undefined behaviour, timeout (> 1 s per input)
# or RSS over 2 GB fails the script; crashing inputs land in build-fuzz/findings/TARGET/.
#   tools/fuzz.sh [--seconds N] [--seed S] [--no-torch] [--tests] [-j N] [TARGET...]
#   defaults: 30 s per target, every target, 2 at a time, a random libFuzzer seed. --seed fixes
#   it, so a CI finding replays from the same corpus. --tests also builds the non-torch test
#   suites in the same ASan + UBSan build and runs them first (what CI does).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
secs=30
seed=0
torch=ON
tests=0
jobs=2
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) secs=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --no-torch) torch=OFF; shift ;;
    --tests) tests=1; shift ;;
    -j) jobs=$2; shift 2 ;;
    -h|--help) sed -n 2,9p "$0"; exit 0 ;;
    *) targets+=("$1"); shift ;;
  esac
done
# Torch and non-torch builds live apart so switching does not rebuild everything; corpora and
# findings are shared under build-fuzz/.
state=$root/build-fuzz
build=$state
[ "$torch" = ON ] && build=$root/build-fuzz-torch
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -gline-tables-only" -DCMAKE_CXX_COMPILER=clang++ \
  -DMASKCTL_FUZZ=ON -DMASKCTL_WITH_TORCH=$torch -DMASKCTL_BUILD_BENCH=OFF >/dev/null
all=(fuzz_bvh fuzz_npy fuzz_humanml3d_text fuzz_retarget_map fuzz_dataset fuzz_goal_spec fuzz_scene_file fuzz_mesh)
[ "$torch" = ON ] && all+=(fuzz_checkpoint)
[ ${#targets[@]} -eq 0 ] && targets=("${all[@]}")
if [ $tests = 1 ]; then
  ninja -C "$build" "${targets[@]}" test_base test_geometry test_errors test_fuzz_regressions
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 LSAN_OPTIONS=suppressions=$root/tests/lsan.supp \
    ctest --test-dir "$build" -j "$(nproc)" --output-on-failure
else
  ninja -C "$build" "${targets[@]}"
fi
data=${MASKCTL_DATA:-$root/../shared/data}
declare -A dict=([fuzz_bvh]=bvh [fuzz_npy]=npy [fuzz_goal_spec]=yaml [fuzz_scene_file]=yaml [fuzz_retarget_map]=yaml
                 [fuzz_mesh]=mesh [fuzz_checkpoint]=binary [fuzz_dataset]=binary [fuzz_humanml3d_text]=yaml)
run_one() {
  local t=$1 name=${1#fuzz_}
  local work=$state/corpus/$name
  mkdir -p "$work" "$state/findings/$name"
  [ -d "$root/tests/corpus/$name" ] && cp -n "$root/tests/corpus/$name"/* "$work"/ 2>/dev/null || true
  if [ "$t" = fuzz_bvh ] && [ -d "$data/bandai-namco-research-motion/sample" ]; then
    # Real clips are large; the first 4 KB of each (hierarchy and a few frames) seeds the corpus.
    for f in "$data"/bandai-namco-research-motion/sample/*.bvh; do head -c 4096 "$f" > "$work/sample_$(basename "$f")"; done
  fi
  local log=$state/findings/$name/log.txt
  # UBSan halts, so undefined behaviour is a finding like a crash (by default it only prints).
  if ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 "$build/tests/fuzz/$t" "$work" -dict="$root/tests/fuzz/dict/${dict[$t]}.dict" \
      -max_total_time="$secs" -seed="$seed" -timeout=1 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
      -artifact_prefix="$state/findings/$name/" >"$log" 2>&1; then
    echo "== $t ${secs}s ok: $(grep -aE '^stat::number_of_executed_units' "$log" | awk '{print $2}') runs," \
      "$(grep -aE '^stat::average_exec_per_sec' "$log" | awk '{print $2}')/s, $(grep -aoE 'cov: [0-9]+ ft: [0-9]+' "$log" | tail -1)," \
      "peak RSS $(grep -aE '^stat::peak_rss_mb' "$log" | awk '{print $2}') MB"
  else
    echo "!! $t failed; findings in $state/findings/$name/"; tail -40 "$log"; return 1
  fi
}
export -f run_one
export build state root data secs seed
export dict_decl="$(declare -p dict)"
status=0
printf '%s\n' "${targets[@]}" | xargs -P "$jobs" -I{} bash -c 'eval "$dict_decl"; run_one {}' || status=1
# 3 = a fuzz finding (the test suites above failing exits earlier with ctest's status).
[ $status -eq 0 ] || exit 3
