#!/usr/bin/env bash
# The ROS node's latency (docs/ros.md): from a 640 x 480 cloud published to its objects message
# received, split by stage, for mOSD learn36 (six objects), with a memory taught learn33's
# objects (4 categories, 8 instances) by METHOD, the node on THREADS threads.
#
#   experiments/ros_latency.sh [--method hybrid] [--threads 2] [--count 30] [--scene learn36]
#
# Starts its own roscore on a free loopback port (ROS_HOME in a temporary folder), the node and
# oe3d_ros_latency, which publishes one cloud at a time (the next once the previous one's
# objects arrived) and prints the median, mean and 90th percentile of each stage in ms.
set -euo pipefail
method=hybrid threads=2 count=30 scene=learn36
while [[ $# -gt 0 ]]; do
  case "$1" in
    --method) method="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --count) count="$2"; shift 2 ;;
    --scene) scene="$2"; shift 2 ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    *) echo "ros_latency.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
source "$(dirname "${BASH_SOURCE[0]}")/ros_common.sh"
start_roscore
make_memory "$method"
start_node _threads:="$threads"
echo "method $method, threads $threads, $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
"$build/ros/oe3d_ros_latency" "$scenes/$scene.pcd" --count "$count"
