#!/usr/bin/env bash
# Speed of the evaluation (docs/evaluation.md "Benchmarks"): a cold-cache 10-fold run of hybrid
# on restaurant20 (features included), and 10 open-ended runs.
set -euo pipefail
cd "$(dirname "$0")/.."
data="${OE3D_DATA_DIR:-$(cd .. && pwd)/shared/data}/restaurant20"
bin="${OE3D_BIN:-build/apps/oe3d/oe3d}"
cache="$(mktemp -d)"
trap 'rm -rf "$cache"' EXIT
echo "cold-cache 10-fold hybrid:"
/usr/bin/time -f "%e s wall, %U s user" "$bin" evaluate crossval "$data" --method hybrid --cache "$cache"
echo "10 open-ended runs of hybrid (warm cache):"
/usr/bin/time -f "%e s wall, %U s user" "$bin" evaluate open-ended "$data" --method hybrid --runs 10 --cache "$cache"
