#!/usr/bin/env bash
# Loads every OBJ model of Debian's Sweet Home 3D furniture catalogues (sweethome3d-furniture:
# /usr/share/sweethome3d/furniture/*.sh3f, zip files of OBJ + MTL + PNG/JPEG) with the mesh
# reader, and reports how many load, why the others fail, and the speed (bytes/s of OBJ text):
#
#   experiments/mesh_models.sh [--benchmark PATH] [--catalogues DIR]
#
# The models are extracted to a temporary folder (about 380 MB, removed at the end) and read by
# oe3d_mesh_benchmark (benchmarks/io/mesh_benchmark.cpp, BM_ObjModels), one thread.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
benchmark="$here/../build/benchmarks/io/oe3d_mesh_benchmark"
catalogues=/usr/share/sweethome3d/furniture
while [[ $# -gt 0 ]]; do
  case "$1" in
    --benchmark) benchmark="$2"; shift 2 ;;
    --catalogues) catalogues="$2"; shift 2 ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) echo "mesh_models.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
if [[ ! -x "$benchmark" ]]; then
  echo "mesh_models.sh: $benchmark not built (cmake --build build --target oe3d_mesh_benchmark)" >&2
  exit 1
fi
shopt -s nullglob
files=("$catalogues"/*.sh3f)
if [[ ${#files[@]} -eq 0 ]]; then
  echo "mesh_models.sh: no .sh3f in $catalogues (apt-get install sweethome3d-furniture)" >&2
  exit 1
fi
models="$(mktemp -d)"
trap 'rm -rf "$models"' EXIT
for file in "${files[@]}"; do
  unzip -q -o "$file" -x '*.properties' 'LICENSE*' -d "$models"
done
echo "$(find "$models" -iname '*.obj' | wc -l) OBJ models from ${#files[@]} catalogues"
OE3D_MESH_DIR="$models" "$benchmark" --benchmark_filter='BM_ObjModels' 2>"$models/failures.txt"
grep '^failed: ' "$models/failures.txt" | sed 's/^failed: //' >"$models/failed.txt" || true
echo "$(wc -l <"$models/failed.txt") models fail to load (LoadObj), by reason:"
sed -E 's/^[^:]*(:[0-9]+)?: //; s/^[^ ]*\.mtl:[0-9]+: //' "$models/failed.txt" |
  sed -E "s/'[^']*'/'...'/g; s/(cannot read (the texture|mtllib '\.\.\.')): .*$/\1/" |
  sort | uniq -c | sort -rn
echo "messages:"
sed "s|$models/||g" "$models/failed.txt"
