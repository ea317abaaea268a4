#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) and runs each for N seconds on the seed
# corpora in tests/corpus/ (plus, at run time only, the real BVH sample clips from
# $MASKCTL_DATA, never committed). A crash, leak, timeout (> 1 s per input) or RSS over 2 GB
# fails the script; crashing inputs land in build-fuzz/findings/TARGET/.
#   tools/fuzz.sh [--seconds N] [--no-torch] [TARGET...]     (default: 30 s, every target)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
secs=30
torch=ON
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) secs=$2; shift 2 ;;
    --no-torch) torch=OFF; shift ;;
    -h|--help) sed -n 2,7p "$0"; exit 0 ;;
    *) targets+=("$1"); shift ;;
  esac
done
build=$root/build-fuzz
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DMASKCTL_FUZZ=ON -DMASKCTL_WITH_TORCH=$torch -DMASKCTL_BUILD_BENCH=OFF >/dev/null
all=(fuzz_bvh fuzz_npy fuzz_humanml3d_text fuzz_retarget_map fuzz_dataset fuzz_goal_spec fuzz_scene_file fuzz_mesh)
[ "$torch" = ON ] && all+=(fuzz_checkpoint)
[ ${#targets[@]} -eq 0 ] && targets=("${all[@]}")
ninja -C "$build" "${targets[@]}"
data=${MASKCTL_DATA:-$root/../shared/data}
declare -A dict=([fuzz_bvh]=bvh [fuzz_npy]=npy [fuzz_goal_spec]=yaml [fuzz_scene_file]=yaml [fuzz_retarget_map]=yaml
                 [fuzz_mesh]=mesh [fuzz_checkpoint]=binary [fuzz_dataset]=binary [fuzz_humanml3d_text]=yaml)
status=0
for t in "${targets[@]}"; do
  name=${t#fuzz_}
  work=$build/corpus/$name
  mkdir -p "$work" "$build/findings/$name"
  [ -d "$root/tests/corpus/$name" ] && cp -n "$root/tests/corpus/$name"/* "$work"/ 2>/dev/null || true
  if [ "$t" = fuzz_bvh ] && [ -d "$data/bandai-namco-research-motion/sample" ]; then
    # Real clips are large; the first 4 KB of each (hierarchy and a few frames) seeds the corpus.
    for f in "$data"/bandai-namco-research-motion/sample/*.bvh; do head -c 4096 "$f" > "$work/sample_$(basename "$f")"; done
  fi
  echo "== $t: ${secs}s"
  if ! ASAN_OPTIONS=detect_leaks=1 "$build/tests/fuzz/$t" "$work" -dict="$root/tests/fuzz/dict/${dict[$t]}.dict" \
      -max_total_time="$secs" -timeout=1 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
      -artifact_prefix="$build/findings/$name/" 2>"$build/findings/$name/log.txt"; then
    echo "!! $t failed; see $build/findings/$name/"; tail -30 "$build/findings/$name/log.txt"; status=1
  fi
  grep -E "^stat::(number_of_executed_units|average_exec_per_sec|new_units_added|peak_rss_mb)|cov: " "$build/findings/$name/log.txt" | tail -5 || true
done
exit $status
