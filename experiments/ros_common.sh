# Shared by experiments/ros_latency.sh and ros_markers.sh (sourced): the build's programs, a
# roscore on a free loopback port with its files in a temporary folder, a memory taught from
# mOSD learn33 (as experiments/scene_demo.sh teaches it), and the node on it. Every process
# started here is stopped by its pid on exit.

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build="${OE3D_BUILD_DIR:-$here/../build}"
data="${OE3D_DATA_DIR:-$here/../../shared/data}"
scenes="$data/mosd_learn"
for program in apps/oe3d/oe3d ros/oe3d_ros ros/oe3d_ros_latency ros/oe3d_ros_draw; do
  [[ -x "$build/$program" ]] || { echo "$0: no $build/$program (build the ros targets)" >&2; exit 1; }
done
[[ -d "$scenes" ]] || { echo "$0: no data in $scenes (set OE3D_DATA_DIR)" >&2; exit 1; }
command -v roscore >/dev/null || { echo "$0: no roscore (scripts/setup --ros)" >&2; exit 1; }

work="$(mktemp -d)"
pids=()
stop_all() {
  for (( i=${#pids[@]}-1; i>=0; i-- )); do
    kill -INT "${pids[i]}" 2>/dev/null || true
    wait "${pids[i]}" 2>/dev/null || true
  done
  rm -rf "$work"
}
trap stop_all EXIT

port="$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_IP=127.0.0.1 ROS_HOME="$work/ros_home"
export ROS_LOG_DIR="$work/ros_log" PYTHONPATH="$build/ros/python${PYTHONPATH:+:$PYTHONPATH}"
unset ROS_HOSTNAME

start_roscore() {
  roscore -p "$port" > "$work/roscore.log" 2>&1 &
  pids+=($!)
  for _ in $(seq 1 150); do
    rosnode list 2>/dev/null | grep -q /rosout && return 0
    sleep 0.2
  done
  echo "$0: roscore did not start: $(cat "$work/roscore.log")" >&2
  exit 1
}

# make_memory METHOD: $work/scene.oe3d taught learn33's objects.
make_memory() {
  "$build/apps/oe3d/oe3d" scene teach "$work/scene.oe3d" "$scenes/learn33.pcd" --create \
    --method "$1" --labels "0=cookie-tin,1=pot,2=bowl,130x270=bowl,3=mug,7=mug,4=mug,6=mug" \
    > /dev/null
}

# start_node [_param:=value...]
start_node() {
  "$build/ros/oe3d_ros" _memory:="$work/scene.oe3d" "$@" > "$work/node.log" 2>&1 &
  pids+=($!)
  for _ in $(seq 1 150); do
    rosservice list 2>/dev/null | grep -q /oe3d_ros/teach && return 0
    sleep 0.2
  done
  echo "$0: the node did not start: $(cat "$work/node.log")" >&2
  exit 1
}
