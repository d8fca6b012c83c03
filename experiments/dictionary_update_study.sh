#!/usr/bin/env bash
# Hybrid's category dictionary update rules in the open-ended protocol (issue 14,
# docs/methods.md): 10 runs at each seed for each rule, one result file per rule and seed, then
# their summary over all runs. Cross-validation is not part of it: it teaches each category in
# one call, so every dictionary is created, never updated, and every rule gives the same result.
#
#   experiments/dictionary_update_study.sh [RULE...]   (default: recluster bounded summary sequential)
# Environment: OE3D_BIN (default build/apps/oe3d/oe3d), OE3D_DATA_DIR, SEEDS (1 2 3 4 5),
# OUT (experiments/results).
set -euo pipefail
cd "$(dirname "$0")/.."
data="${OE3D_DATA_DIR:-$(cd .. && pwd)/shared/data}/restaurant20"
oe3d="${OE3D_BIN:-build/apps/oe3d/oe3d}"
out="${OUT:-experiments/results}"
rules=("$@")
[ ${#rules[@]} -gt 0 ] || rules=(recluster bounded summary sequential)
summary_args=()
for rule in "${rules[@]}"; do
    for seed in ${SEEDS:-1 2 3 4 5}; do
        file="$out/open_ended_hybrid_dictupdate_${rule}_seed${seed}.json"
        "$oe3d" evaluate open-ended "$data" --method hybrid --runs 10 --seed "$seed" \
            --dictionary-update "$rule" --out "$file" >/dev/null
    done
    summary_args+=("$rule" "$out/open_ended_hybrid_dictupdate_${rule}_seed*.json")
done
python3 experiments/summarise_open_ended.py "${summary_args[@]}"
