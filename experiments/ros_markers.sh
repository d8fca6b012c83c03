#!/usr/bin/env bash
# The picture of docs/ros.md: what RViz shows of the node's markers on a scene, drawn headless.
# The node (a memory taught learn33's objects by race, as experiments/scene_demo.sh teaches it)
# answers SCENE; oe3d_ros_draw publishes the scene, receives the node's MarkerArray and draws
# its boxes and labels over the camera image.
#
#   experiments/ros_markers.sh [--scene learn38] [--out docs/images/ros/markers.png]
set -euo pipefail
scene=learn38
out="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/docs/images/ros/markers.png"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --scene) scene="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h|--help) sed -n '2,8p' "$0"; exit 0 ;;
    *) echo "ros_markers.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
source "$(dirname "${BASH_SOURCE[0]}")/ros_common.sh"
start_roscore
make_memory race
start_node
mkdir -p "$(dirname "$out")"
"$build/ros/oe3d_ros_draw" "$scenes/$scene.pcd" --out "$out"
"$build/apps/oe3d/oe3d" scene recognize "$work/scene.oe3d" "$scenes/$scene.pcd"
