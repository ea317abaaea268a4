#!/usr/bin/env bash
# Control schedules compared on the same clips with `maskctl eval control` (pelvis, the five
# densities): writes bench/results/control_schedules.json and .md. Every row runs on one machine
# in one go, so the seconds compare as ratios.
#   tools/control_schedules.sh [--data DIR] [--samples N] [--threads T]   (defaults: /work/data/built, 8, 0 = all cores)
# Give --threads 1 when another job holds a core: OpenMP threads that wait for a busy core spin.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
data=/work/data/built
samples=8
threads=0
while [ $# -gt 0 ]; do
  case "$1" in
    --data) data=$2; shift 2 ;;
    --samples) samples=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    -h|--help) sed -n 2,7p "$0"; exit 0 ;;
    *) echo "control_schedules.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
m=${MASKCTL:-$root/build/maskctl}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# name | flags. A row whose name gives a rate pins it with flags, so a change of the defaults cannot
# mislabel it; the first row runs the defaults (and "+ fast" rows on top of them), so its name must
# follow ControlSchedule::fast().
schedules=(
  "fast (default): 150 embedding iterations, lr 0.4 cosine to 0.02|"
  "150 embedding iterations, lr 0.2 cosine to 0.01 (the default until 2026-12-21)|--final-lr 0.2"
  "150 embedding iterations, constant lr 0.4|--final-lr 0.4 --lr-end-ratio 1"
  "300 embedding iterations, constant lr 0.1|--lr-end-ratio 1 --final-lr 0.1 --final-iterations 300"
  "300 embedding iterations, lr 0.4 cosine|--final-lr 0.4 --final-iterations 300"
  "5 logits iterations per step + fast|--iterations-per-step 5"
  "10 logits iterations per step + fast|--iterations-per-step 10"
  "reference: 10 x 100 logits + 600 embedding, constant 6e-2|--schedule reference"
)
i=0
for s in "${schedules[@]}"; do
  name=${s%%|*}
  flags=${s#*|}
  echo "== $name" >&2
  # shellcheck disable=SC2086
  "$m" -q --threads "$threads" eval control --data "$data" --samples "$samples" --joints pelvis $flags --json > "$work/$i.json"
  printf '%s\n%s\n' "$name" "maskctl eval control --data $data --samples $samples --joints pelvis $flags" > "$work/$i.txt"
  i=$((i + 1))
done
python3 - "$work" "$i" "$root/bench/results/control_schedules" "$samples" "$threads" <<'PY'
import json, os, sys
work, n, out, samples, threads = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5]
rows = []
for k in range(n):
    name, cmd = open(os.path.join(work, f"{k}.txt")).read().splitlines()
    j = json.load(open(os.path.join(work, f"{k}.json")))
    rows.append({"schedule": name, "command": cmd, "result": j})
machine = rows[0]["result"]["machine"]
md = ["# Control schedules on the same clips (pelvis, five densities)", "",
      "Command: `tools/control_schedules.sh --samples " + samples + " --threads " + threads + "`", "", "Machine: " + machine + " (2 cores)", "",
      "This project's model and data (Bandai Namco Research Motion), " + ("with the Logits Regularizer (the model folder's control.ckpt)"
      if rows[0]["result"].get("regularizer") else "no Logits Regularizer") + "; not HumanML3D",
      "numbers. Each clip's five densities run as one batch; seconds per motion = batch time / 5. Foot skating",
      "of the same prompts without control: %.4f; of the clips themselves: %.4f." % (rows[0]["result"]["mean"]["foot_skate_uncontrolled"],
      rows[0]["result"]["mean"]["foot_skate_ground_truth"]), "",
      "| schedule | Avg. err (cm) | Traj. err (0.2 m) | within 1 cm | foot skate | decoder passes | s/motion | Avg. err per density 1 / 2 / 5 / 25% / 100% (cm) |",
      "| --- | --- | --- | --- | --- | --- | --- | --- |"]
for r in rows:
    m = r["result"]["mean"]
    per = " / ".join("%.2f" % (100 * d["controlled"]["avg_err_m"]) for d in r["result"]["densities"])
    md.append("| %s | %.2f | %.3f | %.2f | %.4f | %.0f | %.2f | %s |" % (r["schedule"], 100 * m["controlled"]["avg_err_m"],
              m["controlled"]["traj_err_20cm"], m["met_fraction"], m["foot_skate"], m["decoder_passes"], m["seconds_per_motion"], per))
md += ["", "Uncontrolled Avg. err on these targets: %.2f cm." % (100 * rows[0]["result"]["mean"]["uncontrolled"]["avg_err_m"]), "",
       "Commands, one per row:", ""] + ["- `%s`" % r["command"] for r in rows]
for path, text in ((out + ".md", "\n".join(md) + "\n"), (out + ".json", json.dumps({"machine": machine, "rows": rows}, indent=2) + "\n")):
    tmp = path + ".tmp"
    open(tmp, "w").write(text)
    os.replace(tmp, path)
print("\n".join(md))
PY
