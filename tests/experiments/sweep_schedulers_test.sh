#!/usr/bin/env bash
# Runs one small sweep grid three ways and checks that they agree configuration by
# configuration (wall times and thread counts aside): locally (one `oe3d sweep`), as a three-task Slurm job array on a one-node
# cluster started on localhost (experiments/slurm/submit.sh, with its dependent summary job),
# and as three GNU parallel jobs. The grid: 6 hybrid configurations (V x V^c), 3-fold, on 30
# views each of mug, cup, cocacola and pepsi from restaurant20 (linked, never copied).
#
#   tests/experiments/sweep_schedulers_test.sh OE3D [slurm|parallel|all]
#
# Needs OE3D_DATA_DIR (default ../shared/data beside the repository); prints SKIPPED and exits
# 0 without it unless OE3D_REQUIRE_DATA=1. Bounded: the Slurm jobs must end within 10 minutes.
set -euo pipefail
oe3d=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
which=${2:-all}
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
data=${OE3D_DATA_DIR:-$repo/../shared/data}
if [ ! -d "$data/restaurant20" ]; then
    if [ "${OE3D_REQUIRE_DATA:-0}" = 1 ]; then
        echo "FAILED: OE3D_REQUIRE_DATA=1 but $data/restaurant20 is missing" >&2
        exit 1
    fi
    echo "SKIPPED: no restaurant20 in $data"
    exit 0
fi

work=$(mktemp -d)
cluster=""
cleanup() {
    if [ -n "$cluster" ]; then "$here/local_slurm.sh" stop "$cluster" || true; fi
    rm -rf "$work"
}
trap cleanup EXIT
export XDG_CACHE_HOME="$work/cache"

for category in mug cup cocacola pepsi; do
    mkdir -p "$work/data/$category"
    for i in $(seq 0 29); do
        ln -s "$data/restaurant20/$category/${category}_$i.pcd" "$work/data/$category/"
    done
done
cat >"$work/grid.json" <<'GRID'
{"fixed": {"method": "hybrid", "folds": 3, "seed": 1, "split": "view", "gibbs_iterations": 20},
 "grid": {"shared_words": [20, 30, 40], "specific_words": [10, 20]}}
GRID

# The sweep-summary table of DIR, its folder name left out.
summary_of() { "$oe3d" sweep-summary "$1" | sed "s| in $1;| in DIR;|"; }

# same_results DIR_A DIR_B: every configuration of the grid finished in both, with equal
# results once wall times are left out; equal sweep-summary tables.
same_results() {
    python3 - "$1" "$2" <<'PY'
import json, pathlib, sys

def strip(value):
    if isinstance(value, dict):
        return {k: strip(v) for k, v in value.items() if k not in ("seconds", "threads")}
    if isinstance(value, list):
        return [strip(v) for v in value]
    return value

def results(folder):
    out = {}
    for path in pathlib.Path(folder).glob("*.json"):
        record = json.loads(path.read_text())
        out[record["hash"]] = strip(record["result"])
    return out

a, b = results(sys.argv[1]), results(sys.argv[2])
if len(a) != 6 or sorted(a) != sorted(b):
    sys.exit(f"configurations differ: {sorted(a)} vs {sorted(b)}")
for key in a:
    if a[key] != b[key]:
        sys.exit(f"configuration {key}: results differ")
print(f"{len(a)} configurations equal")
PY
    diff <(summary_of "$1") <(summary_of "$2")
}

start=$(date +%s)
"$oe3d" sweep "$work/data" --grid "$work/grid.json" --out "$work/local" --threads 2
echo "local sweep: $(($(date +%s) - start)) s"

if [ "$which" = all ] || [ "$which" = slurm ]; then
    cluster="$work/slurm"
    eval "$("$here/local_slurm.sh" start "$cluster")"
    cd "$work"
    ids=$(OE3D="$oe3d" "$repo/experiments/slurm/submit.sh" "$work/data" "$work/grid.json" \
        "$work/slurm-out" 3)
    echo "$ids"
    array=$(echo "$ids" | awk '$1 == "array" {print $2}')
    summary=$(echo "$ids" | awk '$1 == "summary" {print $2}')
    deadline=$(($(date +%s) + 600))
    while [ -n "$(squeue -h -j "$array,$summary" 2>/dev/null)" ]; do
        if [ "$(date +%s)" -gt "$deadline" ]; then
            echo "FAILED: Slurm jobs still queued after 10 minutes" >&2
            squeue >&2
            exit 1
        fi
        sleep 1
    done
    # The scheduler ran each array task: one log per task, each naming its shard.
    for task in 0 1 2; do
        log="$work/oe3d-sweep-${array}_${task}.log"
        [ -f "$log" ] || { echo "FAILED: no log of array task $task" >&2; ls "$work" >&2; exit 1; }
        grep -q "task $task on .*: shard $task/3" "$log" ||
            { echo "FAILED: task $task's log:" >&2; cat "$log" >&2; exit 1; }
        sed "s/^/  slurm task $task: /" "$log"
    done
    [ -f "$work/slurm-out/summary.txt" ] || { echo "FAILED: the summary job wrote nothing" >&2; exit 1; }
    grep -q "summary: 0 failed configurations" "$work/slurm-out/summary.txt"
    diff <(summary_of "$work/local"; echo "summary: 0 failed configurations") \
        <(sed "s| in $work/slurm-out;| in DIR;|" "$work/slurm-out/summary.txt")
    same_results "$work/local" "$work/slurm-out"
    "$here/local_slurm.sh" stop "$cluster"
    cluster=""
    echo "slurm: array $array and summary $summary ran; results equal"
fi

if [ "$which" = all ] || [ "$which" = parallel ]; then
    parallel --will-cite --halt now,fail=1 -j 2 --tag \
        "$oe3d" sweep "$work/data" --grid "$work/grid.json" --out "$work/parallel-out" \
        --shard {}/3 --threads 1 ::: 0 1 2
    same_results "$work/local" "$work/parallel-out"
    echo "parallel: 3 shards ran; results equal"
fi
echo "sweep_schedulers_test ($which): passed in $(($(date +%s) - start)) s"
