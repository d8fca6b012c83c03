#!/usr/bin/env bash
# One shard of an open-ended table per array task (experiments/open_ended_table.sh DATASET OUT
# k/N). Submit, e.g. 80 tasks for 8 configurations x 10 runs:
#
#   sbatch --array=0-79 --export=ALL,DATASET=$PWD/catalogue40,OUT=$PWD/table3 \
#     experiments/slurm/open_ended.sbatch
#
# from the repository's root (or set OE3D_EXPERIMENTS to its experiments folder), then pool:
# experiments/pool_open_ended.py OUT. Resumable as open_ended_table.sh is.
# OE3D_BIN: the oe3d program (default build/apps/oe3d/oe3d of this checkout).
#SBATCH --job-name=oe3d-open-ended
#SBATCH --cpus-per-task=1
#SBATCH --output=oe3d-open-ended-%A_%a.log
set -euo pipefail
: "${DATASET:?set DATASET (the dataset folder)}" "${OUT:?set OUT (the results folder)}"
: "${SLURM_ARRAY_TASK_ID:?run as a job array (sbatch --array=0-N)}"
task=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-0}))
# Slurm runs a copy of this script: the experiments folder is found from where it was submitted.
here=${OE3D_EXPERIMENTS:-${SLURM_SUBMIT_DIR:-$PWD}/experiments}
THREADS=${SLURM_CPUS_PER_TASK:-1} exec "$here/open_ended_table.sh" "$DATASET" "$OUT" \
  "$task/${SLURM_ARRAY_TASK_COUNT:?}"
