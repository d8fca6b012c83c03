#!/usr/bin/env bash
# Issue 12, the open-ended protocol with ESF (docs/results.md section 9): the simulated teacher
# on restaurant20 (10 runs, --seed 1) with the recommended preset, with ESF alone, and with
# every method + the ESF channel (weight 1), one command each (the methods of one command share
# the features). Result files go to $OUT (default experiments/results); a file that exists is
# kept. Environment: OE3D_BIN (default build/apps/oe3d/oe3d), OE3D_DATA_DIR, OUT, THREADS (2),
# ONLY (configuration names to run, default all).
set -euo pipefail
cd "$(dirname "$0")/.."
data="${OE3D_DATA_DIR:-$(cd .. && pwd)/shared/data}"
oe3d="${OE3D_BIN:-build/apps/oe3d/oe3d}"
out="${OUT:-experiments/results}"
threads="${THREADS:-2}"
seed="${SEED:-1}"
mkdir -p "$out"
configs=(
  "recommended|--preset recommended"
  "esf|--method esf"
  "esf1|--methods bow,lda,local-lda,generic,hybrid,race --esf-weight 1"
)
for config in "${configs[@]}"; do
  IFS='|' read -r name options <<<"$config"
  if [ -n "${ONLY:-}" ] && [[ " $ONLY " != *" $name "* ]]; then continue; fi
  file="$out/open_ended_esfstudy_${name}_seed${seed}.json"
  if [ -e "$file" ]; then
    echo "kept $file"
    continue
  fi
  echo "+ oe3d evaluate open-ended $data/restaurant20 --runs 10 --seed $seed $options"
  start=$(date +%s)
  # shellcheck disable=SC2086  # $options is a list of words
  nice -n 10 "$oe3d" evaluate open-ended "$data/restaurant20" --runs 10 --seed "$seed" \
    --threads "$threads" $options --out "$file"
  echo "$name: $(($(date +%s) - start)) s"
done
