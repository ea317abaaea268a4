#!/usr/bin/env bash
# Samples at once on the 2 cores: `eval hsi` on the same tasks, seeds and split with --workers 1
# (one sample at a time, as before workers) and --workers 2 (two side by side), each sample on one
# thread, alternating ROUNDS times in one run so both see the same machine. Writes bench/results/hsi_workers.json and .md; the figures of both
# sides must be identical (only the seconds may differ), which the script checks.
#   tools/hsi_workers.sh [ROUNDS]            (MASKCTL=path/to/maskctl, DATA=built dataset folder)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${MASKCTL:-$root/build/maskctl}
data=${DATA:-/work/data/built}
rounds=${1:-2}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
args=(-q --threads 2 eval hsi --data "$data" --samples 6 --tasks hsi3,scenes --specs "$root/objectives/waypoint_path.yaml,$root/objectives/room.yaml" --no-quality --json)
for r in $(seq 1 "$rounds"); do
  for w in 1 2; do "$bin" "${args[@]}" --workers $w > "$tmp/r${r}_w$w.json" 2>/dev/null; done
done
python3 - "$tmp" "$rounds" "$root/bench/results/hsi_workers" "maskctl ${args[*]} --workers {1,2}" "$(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p')" <<'PY'
import json, os, sys
tmp, rounds, out, cmd, machine = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5]
runs = {w: [json.load(open(f"{tmp}/r{r}_w{w}.json")) for r in range(1, rounds + 1)] for w in (1, 2)}
def strip(t):
    return [{k: v for k, v in s.items() if k != "seconds"} for s in t["per_sample"]]
identical = all(strip(a) == strip(b) for r in range(rounds) for a, b in zip(runs[1][r]["tasks"], runs[2][r]["tasks"]))
rows = []
for i, t in enumerate(runs[1][0]["tasks"]):
    one = [run["tasks"][i]["wall_seconds_per_sample"] for run in runs[1]]
    two = [run["tasks"][i]["wall_seconds_per_sample"] for run in runs[2]]
    lat = [run["tasks"][i]["seconds_per_sample"] for run in runs[2]]
    m1, m2 = sum(one) / len(one), sum(two) / len(two)
    rows.append({"task": t["task"], "samples": t["samples"], "wall_s_per_sample_1_worker": one, "wall_s_per_sample_2_workers": two,
                 "latency_s_per_sample_2_workers": lat, "speedup": m1 / m2})
res = {"command": cmd, "machine": machine, "rounds": rounds, "figures_identical": identical, "tasks": rows}
with open(out + ".json.tmp", "w") as f: json.dump(res, f, indent=2)
md = [f"# Samples at once: `eval hsi --workers 1` against `--workers 2`", "", f"Command: `tools/hsi_workers.sh {rounds}`, which runs `{cmd}`, alternating, {rounds} rounds.", "",
      f"Machine: {machine}.", "",
      "Wall seconds per sample (the task's wall time over its samples), each round; 1 worker runs one sample at a time, as `eval hsi` did before workers (its second thread gained nothing: one sample's decoder pass runs 0.83x as fast on two, bench/results/model.md); 2 workers run two side by side. Each sample runs on one thread either way. Latency: one sample's own time beside the other.", "",
      "| task | samples | 1 worker (s) | 2 workers (s) | speed-up | latency with 2 workers (s) |", "| --- | --- | --- | --- | --- | --- |"]
for r in rows:
    f = lambda xs: " / ".join(f"{x:.2f}" for x in xs)
    md.append(f"| {r['task']} | {r['samples']} | {f(r['wall_s_per_sample_1_worker'])} | {f(r['wall_s_per_sample_2_workers'])} | {r['speedup']:.2f}x | {f(r['latency_s_per_sample_2_workers'])} |")
md += ["", "Every per-sample figure (errors, failures, fit residuals, skating, passes) is " + ("identical" if identical else "NOT identical") + " between the two worker counts."]
with open(out + ".md.tmp", "w") as f: f.write("\n".join(md) + "\n")
os.replace(out + ".json.tmp", out + ".json"); os.replace(out + ".md.tmp", out + ".md")
print("\n".join(md))
if not identical: sys.exit(1)
PY
