#!/usr/bin/env bash
# Table III on a data set: the simulated teacher, RUNS runs of every configuration of a table
# (default experiments/grids/table3.tsv), each run a result file OUT/<name>/runs<a>-<b>.json;
# experiments/pool_open_ended.py pools them into one result per configuration and the table.
#
#   experiments/open_ended_table.sh DATASET OUT [SHARD]
#
# Without SHARD every configuration runs in one process (its runs in parallel on THREADS
# cores). With SHARD = k/N (a Slurm array task: experiments/slurm/open_ended.sbatch) the
# (configuration, run) units u with u % N == k run, one process each. Run r is the same run
# whichever process makes it (oe3d evaluate open-ended --first-run). A result file that
# exists is kept, so an interrupted table resumes. Environment: OE3D_BIN (default
# build/apps/oe3d/oe3d), RUNS (10), SEED (1: the pool's sample and, forked by run, each run's
# order), THREADS (2), TABLE, ONLY (configuration names to run), EXTRA (options for every run).
set -euo pipefail
if [ $# -lt 2 ] || [ $# -gt 3 ]; then
  echo "usage: $0 DATASET OUT [k/N]" >&2
  exit 2
fi
root="$(cd "$(dirname "$0")/.." && pwd)"
dataset=$1 out=$2 shard=${3:-}
oe3d="${OE3D_BIN:-$root/build/apps/oe3d/oe3d}"
table="${TABLE:-$root/experiments/grids/table3.tsv}"
runs="${RUNS:-10}" seed="${SEED:-1}" threads="${THREADS:-2}"
task=0 tasks=1
if [ -n "$shard" ]; then
  task=${shard%/*} tasks=${shard#*/}
  case "$task/$tasks" in
    *[!0-9/]* | /* | */) echo "$0: SHARD must be k/N, got $shard" >&2; exit 2 ;;
  esac
  [ "$task" -lt "$tasks" ] || { echo "$0: SHARD k/N needs k < N, got $shard" >&2; exit 2; }
fi
[ -x "$oe3d" ] || { echo "$0: $oe3d: not an executable (set OE3D_BIN)" >&2; exit 1; }
[ -r "$table" ] || { echo "$0: $table: cannot read the table" >&2; exit 1; }

# one_result NAME OPTIONS FIRST COUNT: runs FIRST .. FIRST + COUNT - 1 of one configuration.
one_result() {
  local name=$1 options=$2 first=$3 count=$4
  local file="$out/$name/runs$first-$((first + count - 1)).json"
  if [ -e "$file" ]; then
    echo "kept $file"
    return 0
  fi
  mkdir -p "$out/$name"
  echo "+ oe3d evaluate open-ended $dataset $options --seed $seed --runs $count --first-run $first"
  local start=$SECONDS
  # shellcheck disable=SC2086  # options are lists of words
  nice -n 10 "$oe3d" evaluate open-ended "$dataset" $options ${EXTRA:-} --seed "$seed" \
    --runs "$count" --first-run "$first" --threads "$threads" --out "$file.part"
  mv "$file.part" "$file"
  echo "$name runs $first-$((first + count - 1)): $((SECONDS - start)) s"
}

unit=0
while IFS=$'\t' read -r name options; do
  case "$name" in '' | '#'*) continue ;; esac
  if [ -n "${ONLY:-}" ] && [[ " $ONLY " != *" $name "* ]]; then
    unit=$((unit + runs))
    continue
  fi
  if [ -z "$shard" ]; then
    one_result "$name" "$options" 0 "$runs"
    continue
  fi
  for ((r = 0; r < runs; ++r, ++unit)); do
    if [ $((unit % tasks)) -eq "$task" ]; then one_result "$name" "$options" "$r" 1; fi
  done
done <"$table"
