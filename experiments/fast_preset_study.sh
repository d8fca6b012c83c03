#!/usr/bin/env bash
# The `fast` preset against the paper's hybrid (docs/results.md section 11): object-held-out
# 5-fold cross-validation at seeds 1-5, view-level 10-fold at seeds 1-3, and 10 open-ended runs
# at seed 1, for each preset; the result files go to OUT (default experiments/results/fast_preset).
#   experiments/fast_preset_study.sh        (OE3D_BIN, OE3D_DATA_DIR, OUT)
set -euo pipefail
cd "$(dirname "$0")/.."
data="${OE3D_DATA_DIR:-$(cd .. && pwd)/shared/data}/restaurant20"
bin="${OE3D_BIN:-build/apps/oe3d/oe3d}"
out="${OUT:-experiments/results/fast_preset}"
mkdir -p "$out"
for preset in paper fast; do
    for seed in 1 2 3 4 5; do
        "$bin" evaluate crossval "$data" --preset "$preset" --split instance --folds 5 \
            --seed "$seed" --out "$out/crossval_instance_${preset}_seed$seed.json" >/dev/null
    done
    for seed in 1 2 3; do
        "$bin" evaluate crossval "$data" --preset "$preset" --seed "$seed" \
            --out "$out/crossval_view_${preset}_seed$seed.json" >/dev/null
    done
    "$bin" evaluate open-ended "$data" --preset "$preset" --runs 10 --seed 1 \
        --out "$out/open_ended_${preset}_seed1.json" >/dev/null
done
python3 - "$out" <<'PY'
import json, os, statistics, sys
out = sys.argv[1]
def result(path):
    return json.load(open(path))["results"][0]
for preset in ("paper", "fast"):
    for split, seeds in (("instance", range(1, 6)), ("view", range(1, 4))):
        rows = [result(os.path.join(out, f"crossval_{split}_{preset}_seed{s}.json")) for s in seeds]
        accs = [r["accuracy"]["mean"] for r in rows]
        secs = [r["seconds"] for r in rows]
        print(f"{preset:6s} {split:8s} seeds {len(accs)}: " + " ".join(f"{a:.4f}" for a in accs)
              + f"  mean {statistics.mean(accs):.4f}  seconds {min(secs):.1f}-{max(secs):.1f}")
    r = result(os.path.join(out, f"open_ended_{preset}_seed1.json"))
    print(f"{preset:6s} open-ended: " + json.dumps({k: r[k] for k in r if k in ("summary", "seconds")})[:300])
PY
