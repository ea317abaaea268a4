#!/usr/bin/env bash
# Runs a Google Benchmark target and writes bench/results/NAME.json (Google Benchmark's own JSON,
# with the machine context) and NAME.md (the command, the machine, the table, ratios).
#   tools/bench.sh NAME [BUILD_DIR] [-- extra benchmark flags]      NAME: sdf | model | skeleton | control
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
name=${1:?usage: tools/bench.sh sdf|model|skeleton|control [BUILD_DIR]}
build=${2:-$root/build}
shift $(( $# >= 2 ? 2 : 1 ))
[ "${1:-}" = "--" ] && shift
ninja -C "$build" "bench_$name"
out=$root/bench/results
mkdir -p "$out"
tmp=$(mktemp "$out/.$name.json.XXXXXX")
cmd="$build/bench/bench_$name --benchmark_out=bench/results/$name.json --benchmark_out_format=json $*"
"$build/bench/bench_$name" --benchmark_out="$tmp" --benchmark_out_format=json "$@"
mv "$tmp" "$out/$name.json"
python3 "$root/tools/bench_report.py" "$out/$name.json" "$cmd" > "$out/.$name.md.tmp"
mv "$out/.$name.md.tmp" "$out/$name.md"
echo "wrote bench/results/$name.json and $name.md"
