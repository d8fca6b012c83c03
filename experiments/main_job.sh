#!/usr/bin/env bash
# The main job on the shared data (scripts/run calls it after set-up and build):
#   1. the dataset's layout, 2. features of a real view, 3. the paper's 10-fold cross-validation
#   of its method and BoW on restaurant20, and the recommended configuration (--preset
#   recommended: BoW + ESF + colour + size) beside the paper's Hybrid with whole objects held out,
#   4. the open-ended simulated teacher (10 runs each), 5. a report (SVG/PNG charts +
#   index.html), 6. a perceptual memory taught and asked through the command line.
# Outputs go to $OE3D_OUT (default $XDG_CACHE_HOME/oe3d/main-job); features are cached in
# $XDG_CACHE_HOME/oe3d/features. Nothing is written beside the data.
set -euo pipefail
cd "$(dirname "$0")/.."
data="${OE3D_DATA_DIR:-$(cd .. && pwd)/shared/data}"
out="${OE3D_OUT:-${XDG_CACHE_HOME:-$HOME/.cache}/oe3d/main-job}"
oe3d="${OE3D_BIN:-build/apps/oe3d/oe3d}"
r20="$data/restaurant20"
mkdir -p "$out"
echo "main job: data $data, outputs in $out"

"$oe3d" dataset info "$r20"

"$oe3d" features "$data/fixtures/objects/milk.pcd" --out "$out/milk_features.csv"
echo "features: $(($(wc -l <"$out/milk_features.csv") - 1)) spin images of milk.pcd -> $out/milk_features.csv"

"$oe3d" evaluate crossval "$r20" --methods bow,hybrid --seed 1 --out "$out/crossval.json"
# Whole objects held out (docs/results.md section 8): the paper's Hybrid and the recommended
# configuration on the same folds.
"$oe3d" evaluate crossval "$r20" --method hybrid --split instance --folds 5 --seed 1 \
  --out "$out/crossval_instance_hybrid.json"
"$oe3d" evaluate crossval "$r20" --preset recommended --split instance --folds 5 --seed 1 \
  --out "$out/crossval_instance_recommended.json"
for method in bow hybrid; do
  "$oe3d" evaluate open-ended "$r20" --method "$method" --runs 10 --seed 1 \
    --out "$out/open_ended_$method.json"
done
"$oe3d" evaluate open-ended "$r20" --preset recommended --runs 10 --seed 1 \
  --out "$out/open_ended_recommended.json"
"$oe3d" report "$out/crossval.json" "$out/crossval_instance_hybrid.json" \
  "$out/crossval_instance_recommended.json" "$out/open_ended_bow.json" \
  "$out/open_ended_hybrid.json" "$out/open_ended_recommended.json" --out "$out/report"
echo "report: $out/report/index.html"

memory="$out/restaurant.oe3d"
rm -f "$memory"
"$oe3d" init "$memory" --method hybrid --pool "$r20"
for category in bowl fork mug plate; do
  "$oe3d" teach "$memory" --category "$category" "$r20/$category/${category}_0.pcd" \
    "$r20/$category/${category}_1.pcd" "$r20/$category/${category}_2.pcd"
done
"$oe3d" categories "$memory"
"$oe3d" recognize "$memory" "$r20/fork/fork_13.pcd" "$r20/plate/plate_14.pcd"
echo "main job: done"
