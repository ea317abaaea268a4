#!/usr/bin/env python3
"""Unconstrained generation quality per setting over several seeds (issue 18: choose on val, report on test).

Each setting is a label and, per seed, the JSON pair that `maskctl eval generate --out GEN` and
`maskctl eval text-motion --out TM` wrote with the same --seed. Writes OUT.json and OUT.md: per
setting the mean over seeds, and each seed's figure, of FID_k, FID_g, foot skating against the
ground truth of the same seed's clips, the skeleton fit's worst joint, self-penetration, the learnt
evaluator's FID, MM-Dist and R-precision top-3 against the ground truth's.

  tools/generation_seeds.py --out bench/results/NAME --note "..." \\
      --setting "cfg 3" GEN_1.json TM_1.json GEN_2.json TM_2.json ... --setting "cfg 4" ...

With --generate-only each setting lists eval generate JSON alone, and the learnt evaluator's
figures are left out.
"""
import argparse
import json
import os
import sys

FIGURES = [  # key, heading, how it is read from the pair, digits
    ("fid_k", "FID_k", lambda g, t: g["fid_k"], 2),
    ("fid_g", "FID_g", lambda g, t: g["fid_g"], 2),
    ("foot_skating_ratio", "foot skating / ground truth's", lambda g, t: g["foot_skate_generated"] / g["foot_skate_ground_truth"], 3),
    ("fit_worst_joint_cm", "fit residual, mean of max (cm)", lambda g, t: 100 * g["fit_residual_max_mean_m"], 2),
    ("self_penetration_cm", "self-penetration (cm)", lambda g, t: 100 * g["self_penetration_generated_m"], 2),
    ("learnt_fid", "learnt FID", lambda g, t: t["generated"]["fid"]["mean"], 3),  # the rest: text-motion
    ("mm_dist", "MM-Dist", lambda g, t: t["generated"]["mm_dist"]["mean"], 3),
    ("r_precision_top3_ratio", "R-precision top-3 / ground truth's", lambda g, t: t["top3_ratio_generated_to_ground_truth"], 3),
]


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        sys.exit(f"generation_seeds: {path}: {e}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="OUT: writes OUT.json and OUT.md")
    ap.add_argument("--note", default="", help="a paragraph for the report (model, split, how the settings differ)")
    ap.add_argument("--setting", nargs="+", action="append", required=True, metavar="LABEL GEN.json TM.json",
                    help="a label, then one eval generate JSON and one eval text-motion JSON per seed")
    ap.add_argument("--generate-only", action="store_true", help="settings list eval generate JSON alone")
    a = ap.parse_args()
    figures = FIGURES[:5] if a.generate_only else FIGURES
    step = 1 if a.generate_only else 2
    settings, commands = [], []
    for s in a.setting:
        label, files = s[0], s[1:]
        if not files or len(files) % step:
            sys.exit(f"generation_seeds: setting '{label}': pairs of GEN.json TM.json expected, found {len(files)} files")
        pairs = [(load(files[i]), load(files[i + 1]) if step == 2 else None) for i in range(0, len(files), step)]
        for g, t in pairs:
            for run in (g, t) if t else (g,):
                if "command" not in run:
                    sys.exit(f"generation_seeds: setting '{label}': a file without 'command' is no eval output")
                commands.append(run["command"])
        try:
            per_seed = {k: [how(g, t) for g, t in pairs] for k, _, how, _ in figures}
        except (KeyError, TypeError, ZeroDivisionError) as e:
            sys.exit(f"generation_seeds: setting '{label}': a file lacks {e} (eval generate JSON, then eval text-motion JSON, expected)")
        settings.append({"label": label, "seeds": len(pairs),
                         "mean": {k: sum(v) / len(v) for k, v in per_seed.items()}, "per_seed": per_seed})
    machine = load(a.setting[0][1]).get("machine", "")
    with open(a.out + ".json.tmp", "w") as f:
        json.dump({"note": a.note, "machine": machine, "settings": settings, "commands": commands}, f, indent=1)
    lines = [f"# Unconstrained generation over seeds: {', '.join(s['label'] for s in settings)}", "",
             a.note, "", f"Machine: {machine}", "", "Made by `tools/generation_seeds.py` from these runs' JSON:", ""]
    lines += [f"- `{c}`" for c in commands]
    lines += ["", "Mean over seeds (each seed's figure in brackets).", "",
              "| setting | " + " | ".join(h for _, h, _, _ in figures) + " |",
              "| --- |" + " --- |" * len(figures)]
    for s in settings:
        cells = []
        for k, _, _, d in figures:
            each = ", ".join(f"{v:.{d}f}" for v in s["per_seed"][k])
            cells.append(f"{s['mean'][k]:.{d}f} ({each})")
        lines.append(f"| {s['label']} | " + " | ".join(cells) + " |")
    with open(a.out + ".md.tmp", "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(a.out + ".json.tmp", a.out + ".json")
    os.replace(a.out + ".md.tmp", a.out + ".md")


if __name__ == "__main__":
    main()
