#!/usr/bin/env bash
# One shard of a parameter sweep per array task (oe3d sweep --shard i/N, docs/evaluation.md).
# Submit with experiments/slurm/submit.sh, which also queues the summary job; or by hand:
#
#   sbatch --array=0-9 --export=ALL,DATASET=data/restaurant20,GRID=experiments/grids/paper_table1.json,OUT=sweep/ \
#     experiments/slurm/sweep.sbatch
#
# The array's tasks split the grid (task k of N runs configurations c with c % N == k), so the
# array must be contiguous; a task's shard follows from SLURM_ARRAY_TASK_ID - MIN and
# SLURM_ARRAY_TASK_COUNT. Resumable: submit the same array again and every configuration with
# a finished file in OUT is skipped; one that failed (OUT/<hash>.failed.json) is tried again.
# OE3D: the oe3d program (default: oe3d on PATH). Extra options for `oe3d sweep`: SWEEP_ARGS.
#SBATCH --job-name=oe3d-sweep
#SBATCH --cpus-per-task=2
#SBATCH --output=oe3d-sweep-%A_%a.log
set -euo pipefail
: "${DATASET:?set DATASET (the dataset folder)}" "${GRID:?set GRID (the grid JSON)}" \
  "${OUT:?set OUT (the results folder)}"
: "${SLURM_ARRAY_TASK_ID:?run as a job array (sbatch --array=0-N)}"
task=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-0}))
shard="$task/${SLURM_ARRAY_TASK_COUNT:?}"
echo "oe3d-sweep: job ${SLURM_ARRAY_JOB_ID:-?} task ${SLURM_ARRAY_TASK_ID} on $(hostname -s): shard $shard" >&2
# shellcheck disable=SC2086  # SWEEP_ARGS is a list of options
exec "${OE3D:-oe3d}" sweep "$DATASET" --grid "$GRID" --out "$OUT" --shard "$shard" \
  --threads "${SLURM_CPUS_PER_TASK:-1}" ${SWEEP_ARGS:-}
