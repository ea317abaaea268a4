#!/usr/bin/env bash
# Joint control on the test split over several seeds (issue 16: report on test, mean and spread
# over at least 3 seeds): `maskctl eval control` per joint set and seed, then one table of the
# means and the spread (min..max) over seeds. Writes bench/results/control_seeds.json and .md.
#   tools/control_seeds.sh [--data DIR] [--samples N] [--seeds "1 2 3"] [--joints "pelvis cross"] [--threads T]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
data=/work/data/built
samples=16
seeds="1 2 3"
joints="pelvis cross"
threads=1
m=${MASKCTL:-$root/build/maskctl}
while [ $# -gt 0 ]; do
  case "$1" in
    --data) data=$2; shift 2 ;;
    --samples) samples=$2; shift 2 ;;
    --seeds) seeds=$2; shift 2 ;;
    --joints) joints=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    -h|--help) sed -n 2,6p "$0"; exit 0 ;;
    *) echo "control_seeds.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for j in $joints; do
  for s in $seeds; do
    echo "== $j seed $s" >&2
    "$m" -q --threads "$threads" eval control --data "$data" --split test --samples "$samples" --joints "$j" --seed "$s" --json > "$work/${j}_$s.json"
  done
done
python3 - "$work" "$root/bench/results/control_seeds" "$m --threads $threads eval control --data $data --split test --samples $samples --joints J --seed S" "$joints" "$seeds" <<'PY'
import json, os, sys
work, out, cmd, joints, seeds = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4].split(), sys.argv[5].split()
rows, machine = [], ""
for j in joints:
    runs = [json.load(open(os.path.join(work, f"{j}_{s}.json"))) for s in seeds]
    machine = runs[0]["machine"]
    def col(f):
        v = [f(r) for r in runs]
        return {"mean": sum(v) / len(v), "min": min(v), "max": max(v), "per_seed": v}
    m = lambda r: r["mean"]
    rows.append({
        "joints": j,
        "avg_err_cm": col(lambda r: 100 * m(r)["controlled"]["avg_err_m"]),
        "traj_err_20cm": col(lambda r: m(r)["controlled"]["traj_err_20cm"]),
        "met_fraction": col(lambda r: m(r)["met_fraction"]),
        "worst_density_met_fraction": col(lambda r: min(d["met_fraction"] for d in r["densities"])),
        "foot_skate": col(lambda r: m(r)["foot_skate"]),
        "foot_skate_uncontrolled": col(lambda r: m(r)["foot_skate_uncontrolled"]),
        "fid": col(lambda r: r["quality"]["fid"]),
        "fid_uncontrolled": col(lambda r: r["quality_uncontrolled"]["fid"]),
        "r_precision_top3": col(lambda r: r["quality"]["r_precision_top3"]),
        "seconds_per_motion": col(lambda r: m(r)["seconds_per_motion"]),
        "decoder_passes": col(lambda r: m(r)["decoder_passes"]),
        "wall_seconds_per_motion": col(lambda r: r.get("wall_seconds_per_motion", 0.0)),
    })
json.dump({"command": cmd, "machine": machine, "seeds": seeds, "rows": rows}, open(out + ".json.tmp", "w"), indent=2)
os.replace(out + ".json.tmp", out + ".json")
f = lambda c, k=3: f"{c['mean']:.{k}f} ({c['min']:.{k}f}..{c['max']:.{k}f})"
md = [f"# Joint control on the test split over seeds {', '.join(seeds)}", "", f"Command, per joint set J and seed S: `{cmd}`", "",
      f"Machine: {machine}", "", "Mean over seeds (min..max over seeds); each seed's figures are the mean over the five densities. s/motion: a clip batch's own time over its motions; wall s/motion: the run's wall time over all its motions, with `--threads` clips at once.", "",
      "| joints | Avg. err (cm) | Traj. err (0.2 m) | within tolerance | worst density within tolerance | foot skate (uncontrolled) | FID (uncontrolled) | R-precision top-3 | decoder passes | s/motion | wall s/motion |",
      "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
for r in rows:
    md.append(f"| {r['joints']} | {f(r['avg_err_cm'], 2)} | {f(r['traj_err_20cm'])} | {f(r['met_fraction'])} | {f(r['worst_density_met_fraction'])} | "
              f"{f(r['foot_skate'])} ({r['foot_skate_uncontrolled']['mean']:.3f}) | {f(r['fid'])} ({r['fid_uncontrolled']['mean']:.3f}) | "
              f"{f(r['r_precision_top3'])} | {r['decoder_passes']['mean']:.0f} | {f(r['seconds_per_motion'], 2)} | {f(r['wall_seconds_per_motion'], 2)} |")
open(out + ".md.tmp", "w").write("\n".join(md) + "\n")
os.replace(out + ".md.tmp", out + ".md")
print("\n".join(md))
PY
