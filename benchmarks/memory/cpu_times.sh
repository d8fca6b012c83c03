#!/usr/bin/env bash
# CPU time (user + sys, perf stat) of `oe3d recognize` (mean of 5) and `oe3d teach` of one view on
# a copy of the memory (mean of 3), start-up included, with one wall time of each and the load
# average: the figures to compare two binaries back to back on a shared machine (issue 14).
#
#   benchmarks/memory/cpu_times.sh OE3D_BINARY MEMORY
# Environment: OE3D_DATA_DIR (../shared/data). Needs linux-perf.
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
data=${OE3D_DATA_DIR:-$here/../shared/data}
oe3d=$1
memory=$2
query=$data/restaurant20/cup/cup_51.pcd
view=$data/restaurant20/bowl/bowl_50.pcd
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
cpu() { perf stat -x, -r "$1" -e task-clock "${@:2}" 2>&1 >/dev/null | grep task-clock | cut -d, -f1; }
wall() { { /usr/bin/time -f %e "$@" >/dev/null; } 2>&1; }
recognize=$(cpu 5 "$oe3d" recognize "$memory" "$query")
recognize_wall=$(wall "$oe3d" recognize "$memory" "$query")
cp "$memory" "$scratch/teach.oe3d"
teach=$(cpu 3 "$oe3d" teach "$scratch/teach.oe3d" --category bowl_0 "$view")
teach_wall=$(wall "$oe3d" teach "$scratch/teach.oe3d" --category bowl_0 "$view")
echo "$(basename "$memory") recognize_cpu_ms=$recognize wall_s=$recognize_wall" \
    "teach_cpu_ms=$teach wall_s=$teach_wall load=$(cut -d' ' -f1 /proc/loadavg)"
