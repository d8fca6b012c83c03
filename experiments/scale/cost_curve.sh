#!/usr/bin/env bash
# The evaluation commands' cost against the number of views (docs/scale.md). For each size N:
# a set rendered from the catalogue (the 51 categories with the most models, ties by name: the
# Washington RGB-D set's 51; ceil(N / 51) views a category), then `evaluate open-ended` (its
# features computed cold into a cache of the set's own) and `evaluate crossval` (the same
# features, now cached), each under /usr/bin/time -v. One line per command in OUT/cost_curve.tsv:
# wall time and peak resident memory (time -v), the features' and the protocol's seconds and the
# pool (the result file), the set's and the cache's size on disk.
#
#   experiments/scale/cost_curve.sh WORK OUT [N ...]        (default N: 10000 50000 250000)
#
# WORK holds the rendered sets and their caches (about 2 GB and 28 GB at 250,000 views at the
# default 250 points a view: never inside the repository); OUT the result files, the time -v
# reports and the table (experiments/results/scale/). A set already rendered in WORK is reused.
# Settings (environment): OE3D_BIN (build/apps/oe3d/oe3d), MAX_POINTS (250: the render's point
# budget a view, see docs/scale.md), OPEN_METHODS (bow,hybrid), RUNS (10), CROSSVAL_METHODS
# (bow,hybrid), FOLDS (10), CROSSVAL_MAX_VIEWS (50000: above it cross-validation is not run, its
# agents would hold more than the machine has: docs/scale.md), THREADS (2), SEED (1).
set -euo pipefail
here="$(cd "$(dirname "$0")/../.." && pwd)"
work="${1:?usage: experiments/scale/cost_curve.sh WORK OUT [N ...]}"
out="${2:?usage: experiments/scale/cost_curve.sh WORK OUT [N ...]}"
shift 2
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(10000 50000 250000)
bin="${OE3D_BIN:-$here/build/apps/oe3d/oe3d}"
max_points="${MAX_POINTS:-250}"
open_methods="${OPEN_METHODS:-bow,hybrid}"
runs="${RUNS:-10}"
crossval_methods="${CROSSVAL_METHODS:-bow,hybrid}"
folds="${FOLDS:-10}"
crossval_max_views="${CROSSVAL_MAX_VIEWS:-50000}"
threads="${THREADS:-2}"
seed="${SEED:-1}"
[ -x "$bin" ] || { echo "cost_curve.sh: $bin is not an executable (set OE3D_BIN)" >&2; exit 2; }
mkdir -p "$work" "$out"
case "$(realpath "$work")/" in
    "$here"/*) echo "cost_curve.sh: WORK must not be inside the repository" >&2; exit 2 ;;
esac

# The 51 categories with the most models (ties by name), from the catalogue table.
"$bin" catalogue list | awk 'NR > 2 { print $3 "\t" $1 }' | sort -k1,1nr -k2,2 | head -51 |
    cut -f2 | paste -sd, > "$out/categories.txt"
categories="$(cat "$out/categories.txt")"
count=$(tr , '\n' < "$out/categories.txt" | wc -l)
echo "cost_curve.sh: $count categories: $categories" >&2

table="$out/cost_curve.tsv"
[ -f "$table" ] || printf 'views\tcommand\twall_s\tpeak_rss_mb\tfeatures_s\tcached\tcomputed\tprotocol_s\tpool_views\tpool_rows\tset_mb\tcache_mb\n' > "$table"

# Seconds of "h:mm:ss" or "m:ss.ss" (time -v's wall clock).
seconds() { awk -F: '{ s = 0; for (i = 1; i <= NF; i++) s = s * 60 + $i; print s }'; }

# One command under time -v: its report in OUT/N/NAME.time, its result file in OUT/N/NAME.json.
measure() {
    local n="$1" name="$2" dir="$out/$1"
    shift 2
    mkdir -p "$dir"
    echo "cost_curve.sh: $n views: $name: $*" >&2
    /usr/bin/time -v -o "$dir/$name.time" nice -n 10 "$@" > "$dir/$name.out" 2> "$dir/$name.err"
    local wall rss
    wall=$(grep 'Elapsed (wall clock)' "$dir/$name.time" | awk '{ print $NF }' | seconds)
    rss=$(grep 'Maximum resident set size' "$dir/$name.time" | awk '{ printf "%.0f", $NF / 1024 }')
    printf '%s\t%s\t%s\t%s' "$n" "$name" "$wall" "$rss" >> "$table"
}

# The features' and protocol's seconds and the pool of a result file (the first method's and
# the sum of every method's protocol seconds), and the sizes on disk.
record() {
    local n="$1" json="$2" set="$3" cache="$4"
    python3 - "$json" >> "$table" <<'EOF'
import json, sys
results = json.load(open(sys.argv[1]))["results"]
first = results[0]
features = first["features"]
pool_views = first.get("protocol", {}).get("pool_views")
pool_rows = first.get("protocol", {}).get("pool_rows")
if pool_views is None:  # cross-validation: the first fold's pool
    pool_views, pool_rows = first["folds"][0]["pool_views"], first["folds"][0]["pool_rows"]
protocol = sum(r["seconds"] for r in results)
print(f'\t{features["seconds"]:.1f}\t{features["cache_hits"]}\t{features["computed"]}'
      f'\t{protocol:.1f}\t{pool_views}\t{pool_rows}', end="")
EOF
    printf '\t%s\t%s\n' "$(du -sm "$set" | cut -f1)" "$(du -sm "$cache" | cut -f1)" >> "$table"
}

for n in "${sizes[@]}"; do
    per_category=$(( (n + count - 1) / count ))
    set="$work/set$n"
    cache="$work/cache$n"
    if [ ! -f "$set/manifest.tsv" ]; then
        measure "$n" render "$bin" catalogue render --out "$set" --categories "$categories" \
            --views-per-category "$per_category" --seed "$seed" --max-points "$max_points" \
            --threads "$threads"
        printf '\t\t\t\t\t\t\t%s\t\n' "$(du -sm "$set" | cut -f1)" >> "$table"
    fi
    views=$(($(wc -l < "$set/manifest.tsv") - 1))
    measure "$n" open-ended "$bin" evaluate open-ended "$set" --methods "$open_methods" \
        --runs "$runs" --seed "$seed" --threads "$threads" --cache "$cache" \
        --out "$out/$n/open-ended.json"
    record "$n" "$out/$n/open-ended.json" "$set" "$cache"
    if [ "$views" -le "$crossval_max_views" ]; then
        measure "$n" crossval "$bin" evaluate crossval "$set" --methods "$crossval_methods" \
            --folds "$folds" --seed "$seed" --threads "$threads" --cache "$cache" \
            --out "$out/$n/crossval.json"
        record "$n" "$out/$n/crossval.json" "$set" "$cache"
    else
        echo "cost_curve.sh: $n views: crossval not run ($views views > CROSSVAL_MAX_VIEWS)" >&2
    fi
done
column -t -s $'\t' "$table" >&2
