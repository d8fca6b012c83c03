#!/usr/bin/env bash
# Issue 12's three-seed study on restaurant20, whole objects held out (5-fold): every method
# alone, + the ESF channel, + the colour channel, + both, and the recommended preset, at
# --seed 1, 2, 3 (the seed of the folds, the pools and the methods). One command per
# (configuration, seed) runs every method on the same folds, so the features are extracted
# once (and cached in $XDG_CACHE_HOME/oe3d/features). Result files go to $OUT (default
# experiments/results); a file that exists is kept (delete it to re-run). Then
#   experiments/summarise_crossval.py experiments/results/crossval_instance_esfstudy_*.json
# prints the table of docs/results.md section 8.
#
#   experiments/esf_study.sh [SEEDS...]          (default: 1 2 3)
# Environment: OE3D_BIN (default build/apps/oe3d/oe3d), OE3D_DATA_DIR, OUT, THREADS (2),
# ONLY (a space-separated list of configuration names to run, default all), METHODS (instead of
# each configuration's methods, e.g. METHODS=hybrid,race; the file name lists the methods run).
set -euo pipefail
cd "$(dirname "$0")/.."
data="${OE3D_DATA_DIR:-$(cd .. && pwd)/shared/data}"
oe3d="${OE3D_BIN:-build/apps/oe3d/oe3d}"
out="${OUT:-experiments/results}"
threads="${THREADS:-2}"
seeds=("$@")
[ ${#seeds[@]} -gt 0 ] || seeds=(1 2 3)
mkdir -p "$out"

shape_methods=bow,lda,local-lda,generic,hybrid,race
colour=(--colour-weight 0.2 --colour-space hsv --colour-bins 8x4x4)
# name | methods | options
# in order of importance: every seed of one configuration before the next
configs=(
  "shape|$shape_methods|"
  "esf|esf|"
  "recommended||--preset recommended"
  "esf1|$shape_methods|--esf-weight 1"
  "esf1_colour02hsv844|$shape_methods|--esf-weight 1 ${colour[*]}"
  "colour02hsv844|$shape_methods,esf|${colour[*]}"
  # ESF's own sampling seed (a feature parameter, 1 unless set) varied with the seed: the rows
  # above keep ESF seed 1 at every seed. {seed} stands for the seed.
  "recommended-esfseed||--preset recommended --esf-seed {seed}"
  "esf1-esfsamples5000-esfseed|bow|--esf-weight 1 --esf-samples 5000 --esf-seed {seed}"
  "esf-esfseed|esf|--esf-seed {seed}"
  # The size channel (ViewFeatures::radius), shape only and with the recommended preset.
  "esf1-esfsamples5000-size025-esfseed|bow|--esf-weight 1 --esf-samples 5000 --size-weight 0.25 --esf-seed {seed}"
  "recommended-size025-esfseed||--preset recommended --size-weight 0.25 --esf-seed {seed}"
  "esf1-esfsamples5000-size01-esfseed|bow|--esf-weight 1 --esf-samples 5000 --size-weight 0.1 --esf-seed {seed}"
  "recommended-size01-esfseed||--preset recommended --size-weight 0.1 --esf-seed {seed}"
  "esf1-esfsamples5000-size05-esfseed|bow|--esf-weight 1 --esf-samples 5000 --size-weight 0.5 --esf-seed {seed}"
  "recommended-size05-esfseed||--preset recommended --size-weight 0.5 --esf-seed {seed}"
  "esf-size025-esfseed|esf|--size-weight 0.25 --esf-seed {seed}"
)

for config in "${configs[@]}"; do
  for seed in "${seeds[@]}"; do
    IFS='|' read -r name methods options <<<"$config"
    options="${options//\{seed\}/$seed}"
    if [ -n "${ONLY:-}" ] && [[ " $ONLY " != *" $name "* ]]; then continue; fi
    [ -z "${METHODS:-}" ] || [ -z "$methods" ] || methods="$METHODS"
    file="$out/crossval_instance_esfstudy_${name}_${methods//,/-}_seed${seed}.json"
    [ -n "$methods" ] || file="$out/crossval_instance_esfstudy_${name}_seed${seed}.json"
    if [ -e "$file" ]; then
      echo "kept $file"
      continue
    fi
    method_args=()
    [ -z "$methods" ] || method_args=(--methods "$methods")
    # shellcheck disable=SC2086  # $options is a list of words
    echo "+ oe3d evaluate crossval $data/restaurant20 --split instance --folds 5 --seed $seed ${method_args[*]} $options"
    start=$(date +%s)
    nice -n 10 "$oe3d" evaluate crossval "$data/restaurant20" --split instance --folds 5 \
      --seed "$seed" --threads "$threads" "${method_args[@]}" $options --out "$file"
    echo "$name seed $seed: $(($(date +%s) - start)) s"
  done
done
