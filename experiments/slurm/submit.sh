#!/usr/bin/env bash
# Submits a sweep to Slurm: a job array of TASKS shards (experiments/slurm/sweep.sbatch) and a
# summary job that runs when every task has ended (afterany: it summarises what finished, and
# says how many configurations failed), writing OUT/summary.txt.
#
#   experiments/slurm/submit.sh DATASET GRID OUT TASKS [sbatch options...]
#
# Prints the array's and the summary's job ids ("array ID" / "summary ID"). Environment: OE3D
# (the oe3d program, default the one on PATH), SWEEP_ARGS (extra `oe3d sweep` options).
# Logs: oe3d-sweep-<job>_<task>.log and oe3d-sweep-summary-<job>.log in the submitting folder.
set -euo pipefail
if [ $# -lt 4 ]; then
    echo "usage: $0 DATASET GRID OUT TASKS [sbatch options...]" >&2
    exit 2
fi
dataset=$1 grid=$2 out=$3 tasks=$4
shift 4
case "$tasks" in ''|*[!0-9]*|0) echo "submit.sh: TASKS must be a positive number" >&2; exit 2 ;; esac
here=$(cd "$(dirname "$0")" && pwd)
oe3d=${OE3D:-$(command -v oe3d || true)}
[ -n "$oe3d" ] || { echo "submit.sh: oe3d not found (set OE3D)" >&2; exit 1; }
abs() { (cd "$(dirname "$1")" && echo "$(pwd)/$(basename "$1")"); }
dataset=$(abs "$dataset") grid=$(abs "$grid")
mkdir -p "$out"
out=$(abs "$out")
array=$(sbatch --parsable --array="0-$((tasks - 1))" \
    --export="ALL,OE3D=$oe3d,DATASET=$dataset,GRID=$grid,OUT=$out" "$@" "$here/sweep.sbatch")
array=${array%%;*}
summary=$(sbatch --parsable --job-name=oe3d-sweep-summary --dependency="afterany:$array" \
    --output=oe3d-sweep-summary-%j.log "$@" \
    --wrap="failed=\$(find '$out' -maxdepth 1 -name '*.failed.json' | wc -l); \
'$oe3d' sweep-summary '$out' > '$out/summary.txt'; \
echo \"summary: \$failed failed configurations\" >> '$out/summary.txt'")
summary=${summary%%;*}
echo "array $array"
echo "summary $summary"
