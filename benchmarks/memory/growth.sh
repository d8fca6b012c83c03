#!/usr/bin/env bash
# The memory growth benchmark (issue 14): memories of 200, 1,000, 5,000 and 10,000 instances in
# 100 categories (restaurant20 views taught under 100 category names, built through the library
# by oe3d_memory_growth), and at each size: `oe3d teach` of one view into a category of the
# memory (bowl_0: it holds 2 views at 200 instances, 100 at 10,000, and the category's own
# dictionary and representations are recomputed), `oe3d teach` of the view as a new category
# (what a teach costs beside its category's own work), and `oe3d recognize` of one view, through
# the command line (process start-up included; median of REPEAT runs), the library open until
# ready to recognize (median of 10), and the file's bytes per instance. Then the same memory
# compacted (`oe3d compact`, its time), and a recognition and a new category's teach on it.
#
#   benchmarks/memory/growth.sh [CONFIG...]     CONFIG: hybrid bow hybrid-colour bow-colour
#                                               hybrid-lifetime hybrid-lifetime-colour
#                                               (default the first four)
# Environment: BUILD (build folder, default build-memory), OE3D_DATA_DIR (../shared/data),
# OUT (where the memories go, default ${XDG_CACHE_HOME:-~/.cache}/oe3d/growth; reused when
# present: delete it after changing the file format), SIZES (200,1000,5000,10000),
# CATEGORIES (100), REPEAT (5). Prints one tab-separated row per configuration and size.
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
build=${BUILD:-$here/build-memory}
data=${OE3D_DATA_DIR:-$here/../shared/data}
out=${OUT:-${XDG_CACHE_HOME:-$HOME/.cache}/oe3d/growth}
sizes=${SIZES:-200,1000,5000,10000}
categories=${CATEGORIES:-100}
repeat=${REPEAT:-5}
oe3d=$build/apps/oe3d/oe3d
growth=$build/benchmarks/memory/oe3d_memory_growth
configs=("$@")
[ ${#configs[@]} -gt 0 ] || configs=(hybrid bow hybrid-colour bow-colour)
[ -x "$oe3d" ] && [ -x "$growth" ] || {
    echo "build oe3d_cli and oe3d_memory_growth in $build first" >&2
    exit 2
}
mkdir -p "$out"
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
teach_view=$data/restaurant20/bowl/bowl_50.pcd
query_view=$data/restaurant20/cup/cup_51.pcd

params_of() {
    case $1 in
        hybrid) echo "--param method=hybrid" ;;
        bow) echo "--param method=bow" ;;
        hybrid-colour) echo "--param method=hybrid --param colour_weight=0.1" ;;
        bow-colour) echo "--param method=bow --param colour_weight=0.1" ;;
        # Hybrid for a lifetime (docs/memory.md): the bag of shared words as the shared half
        # (no shared topics to re-learn, so a teach touches only its category) and the bounded
        # category dictionary update.
        hybrid-lifetime)
            echo "--param method=hybrid --param bow_shared_half=true --param dictionary_update=bounded" ;;
        hybrid-lifetime-colour)
            echo "--param method=hybrid --param bow_shared_half=true --param dictionary_update=bounded --param colour_weight=0.1" ;;
        *) echo "unknown configuration $1" >&2; exit 2 ;;
    esac
}

# Milliseconds from $1 to $2, two $EPOCHREALTIME readings (bash's clock: no process is started
# to read it, so the interval holds only the command; `date` added 4-8 ms on the VM).
ms_between() { echo $(((${2//[.,]/} - ${1//[.,]/}) / 1000)); }

# Runs the command (output discarded) and prints its wall time in milliseconds.
timed_ms() {
    local t0=$EPOCHREALTIME
    "$@" >/dev/null
    ms_between "$t0" "$EPOCHREALTIME"
}

median() { sort -n | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }

printf 'config\tinstances\tteach_ms\tteach_new_ms\trecognize_ms\topen_ms\tkb_per_instance\tfile_mb\tcompact_ms\trecognize_compacted_ms\tteach_new_compacted_ms\n'
for config in "${configs[@]}"; do
    last=${sizes##*,}
    if [ ! -f "$out/${config}_${last}.oe3d" ]; then
        # shellcheck disable=SC2046
        "$growth" build "$data" "$out" "$config" --sizes "$sizes" --categories "$categories" \
            $(params_of "$config") >&2
    fi
    for size in ${sizes//,/ }; do
        memory=$out/${config}_${size}.oe3d
        bytes=$(stat -L -c %s "$memory")
        copy=$scratch/teach.oe3d
        cp "$memory" "$copy"
        # The copy's own writeback is not part of a teach: without this, the first teach's
        # fsync waits for the filesystem to write the whole copy (ext4 ordered data: 0.6 s at
        # 480 MB).
        sync "$copy"
        teach=$(for _ in $(seq "$repeat"); do
            timed_ms "$oe3d" teach "$copy" --category bowl_0 "$teach_view"
        done | median)
        teach_new=$(for k in $(seq "$repeat"); do
            timed_ms "$oe3d" teach "$copy" --category "new_$k" "$teach_view"
        done | median)
        recognize=$(for _ in $(seq "$repeat"); do
            timed_ms "$oe3d" recognize "$memory" "$query_view"
        done | median)
        # The same memory compacted (`oe3d compact`: its state and caches on consecutive pages
        # again), then a recognition and a teach of a new category on it.
        cp "$memory" "$copy"
        sync "$copy"
        compact_ms=$(timed_ms "$oe3d" compact "$copy")
        recognize_compacted=$(for _ in $(seq "$repeat"); do
            timed_ms "$oe3d" recognize "$copy" "$query_view"
        done | median)
        teach_new_compacted=$(for k in $(seq "$repeat"); do
            timed_ms "$oe3d" teach "$copy" --category "new_$k" "$teach_view"
        done | median)
        rm -f "$copy"
        open=$("$growth" open "$memory" --repeat 10)
        printf '%s\t%d\t%d\t%d\t%d\t%s\t%.1f\t%.1f\t%d\t%d\t%d\n' "$config" "$size" "$teach" \
            "$teach_new" "$recognize" "$open" "$(echo "$bytes / $size / 1024" | bc -l)" \
            "$(echo "$bytes / 1048576" | bc -l)" "$compact_ms" "$recognize_compacted" \
            "$teach_new_compacted"
    done
done
