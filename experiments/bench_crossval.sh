#!/usr/bin/env bash
# Speed of the evaluation (docs/evaluation.md "Benchmarks"): a cold-cache 10-fold run of hybrid
# on restaurant20 (features included), and 10 open-ended runs; then the same with the `fast`
# preset (docs/results.md section 11), its features cold again.
set -euo pipefail
cd "$(dirname "$0")/.."
data="${OE3D_DATA_DIR:-$(cd .. && pwd)/shared/data}/restaurant20"
bin="${OE3D_BIN:-build/apps/oe3d/oe3d}"
cache="$(mktemp -d)"
trap 'rm -rf "$cache"' EXIT
for preset in paper fast; do
    rm -rf "${cache:?}"/*
    echo "cold-cache 10-fold hybrid, --preset $preset:"
    /usr/bin/time -f "%e s wall, %U s user" "$bin" evaluate crossval "$data" --preset "$preset" \
        --cache "$cache"
    echo "10 open-ended runs of hybrid, --preset $preset (warm cache):"
    /usr/bin/time -f "%e s wall, %U s user" "$bin" evaluate open-ended "$data" --preset "$preset" \
        --runs 10 --cache "$cache"
done
