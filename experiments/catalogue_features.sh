#!/usr/bin/env bash
# The feature pipeline's cost on a catalogue render (docs/catalogue.md "Timings"): for every
# N-th view of OUT/manifest.tsv, the wall time of `oe3d features VIEW` on one thread (start-up,
# PCD read, voxel keypoints, normals, spin images: what an evaluation pays per view, less the
# start-up), with the view's points and keypoints, summarised per size class.
#
#   experiments/catalogue_features.sh OUT [N]     (N = 50: every 50th view)
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:?usage: experiments/catalogue_features.sh OUT [N]}"
every="${2:-50}"
bin="${OE3D_BIN:-build/apps/oe3d/oe3d}"
csv="$(mktemp)"
trap 'rm -f "$csv"' EXIT
awk -F'\t' -v every="$every" 'NR > 1 && (NR - 2) % every == 0 { print $1 "\t" $5 "\t" $14 }' \
    "$out/manifest.tsv" |
    while IFS=$'\t' read -r view size_class points; do
        start=$EPOCHREALTIME
        "$bin" features "$out/$view" --out "$csv" --threads 1
        end=$EPOCHREALTIME
        keypoints=$(($(wc -l < "$csv") - 1))
        echo -e "$size_class\t$points\t$keypoints\t$(echo "($end - $start) * 1000" | bc)"
    done |
    awk -F'\t' '
        { n[$1]++; points[$1] += $2; keypoints[$1] += $3; ms[$1] += $4
          if ($4 > max[$1]) max[$1] = $4 }
        END {
            printf "%-10s %6s %12s %14s %10s %10s\n", "class", "views", "mean points",
                   "mean keypoints", "mean ms", "max ms"
            for (c in n) printf "%-10s %6d %12.0f %14.0f %10.1f %10.1f\n", c, n[c],
                   points[c] / n[c], keypoints[c] / n[c], ms[c] / n[c], max[c]
        }'
