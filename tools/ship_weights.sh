#!/usr/bin/env bash
# Copies a training run's best checkpoints (no optimizer state) into models/default/ and writes
# models/default/manifest.json (files, sizes, sha256, steps, configs), and the text-motion
# evaluator (RUN/evaluator_best.ckpt) and the Logits Regularizer (RUN/control_best.ckpt) when
# there are. The checkpoints are
# re-verified by loading them with `maskctl generate` before anything is replaced.
#   tools/ship_weights.sh RUN_DIR [MASKCTL_BINARY]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
run=${1:?usage: tools/ship_weights.sh RUN_DIR [MASKCTL]}
bin=${2:-$root/build/maskctl}
stage=$(mktemp -d "$root/models/.default.XXXXXX")
trap 'rm -rf "$stage"' EXIT
cp "$run/tokenizer_best.ckpt" "$stage/tokenizer.ckpt"
cp "$run/t2m_best.ckpt" "$stage/t2m.ckpt"
cp "$run/residual_best.ckpt" "$stage/residual.ckpt"
# The text-motion evaluator ships beside the generator when the run trained one.
[ -f "$run/evaluator_best.ckpt" ] && cp "$run/evaluator_best.ckpt" "$stage/evaluator.ckpt"
# So does MaskControl's Logits Regularizer (train control); loading checks it was trained over this t2m.
[ -f "$run/control_best.ckpt" ] && cp "$run/control_best.ckpt" "$stage/control.ckpt"
"$bin" -q generate --model "$stage" --prompt "a person walks forward" --length 80 --out "$stage/check" >/dev/null
rm -f "$stage"/check*
python3 - "$stage" <<'PY'
import hashlib, json, os, struct, sys
d = sys.argv[1]
files = {}
for f in ("tokenizer.ckpt", "t2m.ckpt", "residual.ckpt", "evaluator.ckpt", "control.ckpt"):
    if not os.path.exists(os.path.join(d, f)):
        continue
    b = open(os.path.join(d, f), "rb").read()
    # MSKCKPT1 | u32 version | u64 meta length | meta JSON ...
    n = struct.unpack("<Q", b[12:20])[0]
    meta = json.loads(b[20:20 + n])
    files[f] = {"bytes": len(b), "sha256": hashlib.sha256(b).hexdigest(), "kind": meta.get("kind"),
                "step": meta.get("step"), "config": meta.get("config")}
json.dump({"files": files, "licence": "CC BY-NC 4.0 (weights trained on the Bandai Namco Research Motion datasets)",
           "attribution": "Bandai Namco Research Inc.; Kobayashi et al., arXiv 2306.08861, 2023",
           "training": "see models/default/README.md"}, open(os.path.join(d, "manifest.json"), "w"), indent=2)
PY
mkdir -p "$root/models/default"
for f in tokenizer.ckpt t2m.ckpt residual.ckpt evaluator.ckpt control.ckpt manifest.json; do
  [ -f "$stage/$f" ] && mv "$stage/$f" "$root/models/default/$f"
done
echo "shipped: $(du -ch "$root"/models/default/*.ckpt | tail -1)"
