#!/usr/bin/env python3
"""MaskControl's ablation over several seeds (issue 16: report on test over at least 3 seeds).

Reads the JSON that `maskctl eval control --ablation --out RUN_S` wrote for each seed and writes
OUT.json and OUT.md: per row (no control, without the regularizer, without the optimisation, full)
the mean over seeds and the spread (min..max) of each figure, each seed's figure the mean over
the densities.

  tools/ablation_seeds.py --out bench/results/NAME --note "what the model folder was" RUN_1.json RUN_2.json ...
"""
import argparse
import json
import os
import sys


def column(values):
    return {"mean": sum(values) / len(values), "min": min(values), "max": max(values), "per_seed": values}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="OUT: writes OUT.json and OUT.md")
    ap.add_argument("--note", default="", help="a paragraph for the report (the model folder, the split)")
    ap.add_argument("runs", nargs="+", help="one eval control --ablation JSON per seed")
    a = ap.parse_args()
    runs = []
    for path in a.runs:
        try:
            with open(path) as f:
                runs.append(json.load(f))
        except (OSError, json.JSONDecodeError) as e:
            sys.exit(f"ablation_seeds.py: {path}: {e}")
        if "arms" not in runs[-1]:
            sys.exit(f"ablation_seeds.py: {path}: no 'arms' (not an eval control --ablation JSON)")
    names = [arm["name"] for arm in runs[0]["arms"]]
    for path, r in zip(a.runs, runs):
        if [arm["name"] for arm in r["arms"]] != names:
            sys.exit(f"ablation_seeds.py: {path}: its rows differ from {a.runs[0]}'s")

    def arm_of(r, name):
        return next(arm["result"] for arm in r["arms"] if arm["name"] == name)

    rows = []
    # "no control": the uncontrolled motions of the first row, scored against the same targets.
    first = names[0]
    rows.append({
        "name": "no control",
        "avg_err_cm": column([100 * arm_of(r, first)["mean"]["uncontrolled"]["avg_err_m"] for r in runs]),
        "traj_err_20cm": column([arm_of(r, first)["mean"]["uncontrolled"]["traj_err_20cm"] for r in runs]),
        "foot_skate": column([arm_of(r, first)["mean"]["foot_skate_uncontrolled"] for r in runs]),
        "fid": column([arm_of(r, first)["quality_uncontrolled"]["fid"] for r in runs]),
        "r_precision_top3": column([arm_of(r, first)["quality_uncontrolled"]["r_precision_top3"] for r in runs]),
        "mm_dist": column([arm_of(r, first)["quality_uncontrolled"]["mm_dist"] for r in runs]),
    })
    for name in names:
        res = [arm_of(r, name) for r in runs]
        rows.append({
            "name": name,
            "avg_err_cm": column([100 * x["mean"]["controlled"]["avg_err_m"] for x in res]),
            "traj_err_20cm": column([x["mean"]["controlled"]["traj_err_20cm"] for x in res]),
            "met_fraction": column([x["mean"]["met_fraction"] for x in res]),
            "worst_density_met_fraction": column([min(d["met_fraction"] for d in x["densities"]) for x in res]),
            "foot_skate": column([x["mean"]["foot_skate"] for x in res]),
            "fid": column([x["quality"]["fid"] for x in res]),
            "r_precision_top3": column([x["quality"]["r_precision_top3"] for x in res]),
            "mm_dist": column([x["quality"]["mm_dist"] for x in res]),
            "decoder_passes": column([x["mean"]["decoder_passes"] for x in res]),
            "seconds_per_motion": column([x["mean"]["seconds_per_motion"] for x in res]),
        })
    gt_skate = column([arm_of(r, first)["mean"]["foot_skate_ground_truth"] for r in runs])
    doc = {"commands": [r["command"] for r in runs], "machine": runs[0]["machine"], "note": a.note, "rows": rows,
           "foot_skate_ground_truth": gt_skate}
    tmp = a.out + ".json.tmp"
    with open(tmp, "w") as f:
        json.dump(doc, f, indent=2)
    os.replace(tmp, a.out + ".json")

    def cell(row, key, k=3):
        c = row.get(key)
        return "-" if c is None else f"{c['mean']:.{k}f} ({c['min']:.{k}f}..{c['max']:.{k}f})"

    lines = [f"# MaskControl's ablation over {len(runs)} seeds", "", "Commands:", ""]
    lines += [f"- `{c}`" for c in doc["commands"]]
    lines += ["", f"Machine: {doc['machine']}", "", "Made by `tools/ablation_seeds.py` from the runs' JSON. Mean over seeds "
              "(min..max over seeds); each seed's figure is the mean over its densities. FID is of each density's few motions "
              "scored alone (biased upward: compare rows, not other reports).", ""]
    if a.note:
        lines += [a.note, ""]
    lines += ["| | Avg. err (cm) | Traj. err (0.2 m) | within tolerance | worst density within tolerance | foot skate | FID | "
              "R-precision top-3 | MM-Dist | decoder passes | s/motion |", "| --- |" + " --- |" * 10]
    for r in rows:
        lines.append(f"| {r['name']} | {cell(r, 'avg_err_cm', 2)} | {cell(r, 'traj_err_20cm')} | {cell(r, 'met_fraction')} | "
                     f"{cell(r, 'worst_density_met_fraction')} | {cell(r, 'foot_skate')} | {cell(r, 'fid')} | "
                     f"{cell(r, 'r_precision_top3')} | {cell(r, 'mm_dist')} | {cell(r, 'decoder_passes', 0)} | "
                     f"{cell(r, 'seconds_per_motion', 2)} |")
    lines += ["", f"Ground truth foot skate {gt_skate['mean']:.4f}.", ""]
    tmp = a.out + ".md.tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(lines))
    os.replace(tmp, a.out + ".md")


if __name__ == "__main__":
    main()
