#!/usr/bin/env bash
# The main job on the shared data: feature extraction on real views (later: evaluation).
set -euo pipefail
cd "$(dirname "$0")/.."
data="${OE3D_DATA_DIR:-$(cd .. && pwd)/shared/data}"
out="${OE3D_OUT:-${XDG_CACHE_HOME:-$HOME/.cache}/oe3d/main-job}"
mkdir -p "$out"
echo "main job: data $data, outputs in $out"
build/apps/oe3d/oe3d features "$data/fixtures/objects/milk.pcd" --out "$out/milk_features.csv"
echo "main job: $(($(wc -l < "$out/milk_features.csv") - 1)) spin images of milk.pcd in $out/milk_features.csv"
