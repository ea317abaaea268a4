#!/usr/bin/env bash
# Nothing torn, nothing lost (issue 8): SIGKILL `maskctl data build`, a training run and
# `maskctl generate` at random moments, then check that every output present is complete and
# loads, and that a training run resumed after each kill ends with the same losses as an
# uninterrupted run of the same seed. Tiny configurations on the real sample clips keep it short.
#   kill_test.sh MASKCTL_BINARY SAMPLE_DIR WORK_DIR [KILLS]
set -uo pipefail
cd "$(dirname "$0")/.."  # the source tree: data build finds its phrasing table there
bin=$1
sample=$2
work=$3
kills=${4:-20}
rm -rf "$work"
mkdir -p "$work"
fail() { echo "kill_test: FAIL: $*"; exit 1; }
rand_ms() { echo $(( (RANDOM % $1) + 1 )); }
# Run a command and SIGKILL it after a random delay (or let it finish first).
kill_after() {
  local ms=$1; shift
  "$@" >/dev/null 2>&1 &
  local pid=$!
  sleep "$(awk "BEGIN{print $ms/1000}")"
  kill -9 "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  return 0
}
[ -d "$sample" ] || { echo "kill_test: no sample clips at $sample, skipped"; exit 0; }
M="$bin -q --threads 1"

# 1. data build: killed at random, the dataset folder is either absent/incomplete-without-final
#    files or loads completely.
for i in $(seq 1 "$kills"); do
  kill_after "$(rand_ms 1500)" $M data build --source "bvh:$sample" --out "$work/ds"
  if [ -f "$work/ds/meta.json" ]; then  # written last: the mark of a complete dataset
    $M data check --data "$work/ds" >/dev/null 2>"$work/probe.err" ||
      fail "data build killed at run $i left a dataset that does not load: $(cat "$work/probe.err")"
  fi
  ls "$work/ds" 2>/dev/null | grep -q '\.tmp' && fail "data build left a temporary file visible as an output: $(ls "$work/ds")"
done
$M data build --source "bvh:$sample" --out "$work/ds" >/dev/null 2>&1 || fail "data build after kills failed"
echo "kill_test: data build killed $kills times; outputs complete or absent"

# 2. training: an uninterrupted reference run, then a run killed at random and resumed.
TOK="--width 16 --code-dim 8 --codes 16 --quantizers 2 --batch 4 --window 16 --warmup 2 --save-every 3 --eval-every 1000 --log-every 1 --seed 5"
$M train tokenizer --data "$work/ds" --out "$work/ref" --iterations 24 $TOK >/dev/null 2>&1 || fail "reference training failed"
for i in $(seq 1 "$kills"); do
  kill_after "$(rand_ms 2500)" $M train tokenizer --data "$work/ds" --out "$work/killed" --iterations 24 $TOK
  if [ -f "$work/killed/tokenizer.ckpt" ]; then
    $M eval tokenizer --tokenizer "$work/killed/tokenizer.ckpt" --data "$work/ds" --split train --max-rows 16 >/dev/null 2>"$work/eval.err" ||
      fail "checkpoint after kill $i does not load: $(cat "$work/eval.err")"
  fi
done
$M train tokenizer --data "$work/ds" --out "$work/killed" --iterations 24 $TOK >/dev/null 2>&1 || fail "resumed training failed"
# The last logged loss of each step must agree between the runs (rows repeated after a resume
# are the same steps run again; the last one counts).
python3 - "$work/ref/tokenizer_log.csv" "$work/killed/tokenizer_log.csv" <<'EOF' || fail "resumed losses differ from the uninterrupted run"
import csv, sys
def last(p):
    d = {}
    for r in csv.DictReader(open(p)):
        if r["loss"]:
            d[int(r["step"])] = float(r["loss"])
    return d
a, b = last(sys.argv[1]), last(sys.argv[2])
assert a and a.keys() == b.keys(), (sorted(a), sorted(b))
bad = [(s, a[s], b[s]) for s in a if abs(a[s] - b[s]) > 1e-5 * max(1.0, abs(a[s]))]
print("kill_test: training steps compared:", len(a), "max |diff|:", max(abs(a[s] - b[s]) for s in a))
sys.exit(1 if bad else 0)
EOF

# 3. generate: with a tiny model trained here, killed at random; outputs whole or absent.
TR="--layers 1 --d-model 32 --heads 2 --ff 64 --batch 4 --iterations 4 --warmup 1 --save-every 2 --eval-every 1000"
$M train t2m --data "$work/ds" --out "$work/ref" --tokenizer "$work/ref/tokenizer.ckpt" $TR >/dev/null 2>&1 || fail "t2m training failed"
$M train residual --data "$work/ds" --out "$work/ref" --tokenizer "$work/ref/tokenizer.ckpt" $TR >/dev/null 2>&1 || fail "residual training failed"
mkdir -p "$work/model"
cp "$work/ref/tokenizer.ckpt" "$work/ref/t2m.ckpt" "$work/ref/residual.ckpt" "$work/model/"
for i in $(seq 1 "$kills"); do
  rm -rf "$work/gen"
  mkdir -p "$work/gen"
  kill_after "$(rand_ms 800)" $M generate --model "$work/model" --prompt "a person walks forward" --length 40 --num-samples 3 --out "$work/gen/s"
  for f in "$work"/gen/*; do
    [ -e "$f" ] || continue
    case "$f" in
      *.npy) python3 -c "
import struct,sys
b=open(sys.argv[1],'rb').read(); assert b[:6]==b'\x93NUMPY'; h=struct.unpack('<H',b[8:10])[0]
hdr=b[10:10+h].decode(); shape=eval(hdr)['shape']; n=1
for s in shape: n*=s
assert len(b)-10-h==4*n, (len(b), shape)" "$f" || fail "torn npy after kill $i: $f" ;;
      *.json) python3 -c "import json,sys; json.load(open(sys.argv[1]))" "$f" || fail "torn json after kill $i: $f" ;;
      *.bvh) $M convert "$f" --out "$work/gen_check.npy" >/dev/null 2>&1 || fail "torn bvh after kill $i: $f" ;;
      *) fail "unexpected file after kill $i: $f" ;;
    esac
  done
done
echo "kill_test: generate killed $kills times; every output present was complete"
echo "kill_test: PASS"
