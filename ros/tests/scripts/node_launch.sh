#!/usr/bin/env bash
# ros/README.md's "On a bag", with the launch file: the package folder the build makes
# (build/ros_package) on ROS_PACKAGE_PATH, `roslaunch sonarmap sonarmap.launch` with the README's
# arguments, `rosbag play` of a simulated lakebed, `~save_map` — and the saved map must equal
# `sonarmap map BAG` with poses from /tf, voxel for voxel. A real roscore on loopback. `rosbag play
# --wait-for-subscribers` (only the topics the node reads): without it the first image can go out
# before the node's subscription is connected, and be lost.
# $1 = sonarmap, $2 = source dir, $3 = build dir. Exit 77 (skipped) without ROS.
set -euo pipefail
SONARMAP="$1"; SRC="$2"; BUILD="$3"
NODE="$BUILD/bin/sonarmap_node"; EQUAL="$BUILD/bin/sonarmap_map_equal"
WORK="$(mktemp -d)"
source "$SRC/ros/tests/scripts/lib/roscore.sh"
ros_skip_unless_available "$NODE"
command -v roslaunch >/dev/null || { echo "skipped: roslaunch not on PATH (install ROS 1: scripts/setup.sh)"; exit 77; }
trap 'stop_all; rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; for f in "$WORK"/*.log; do echo "--- $f" >&2; tail -20 "$f" >&2; done; exit 1; }

FRAMES=4
"$SONARMAP" simulate lakebed -o "$WORK/lakebed" --frames $FRAMES --seed 3 -q >/dev/null || fail "simulate"
"$SONARMAP" bag "$WORK/lakebed" -o "$WORK/lakebed.bag" >/dev/null || fail "sonarmap bag"
first_sensor_yaml "$WORK/lakebed/dataset.yaml" "$WORK/oculus.yaml" || fail "oculus.yaml"
printf 'map: {voxel_size_m: 0.25}\n' >"$WORK/config.yaml"  # coarse voxels keep the test small
"$SONARMAP" map "$WORK/lakebed.bag" -o "$WORK/offline" -c "$WORK/config.yaml" -q --no-voxels-csv \
  --image-topic /sonarmap/oculus/image --sonar "$WORK/oculus.yaml" --pose-topic /tf >/dev/null || fail "sonarmap map BAG"

start_roscore
export ROS_PACKAGE_PATH="$BUILD/ros_package${ROS_PACKAGE_PATH:+:$ROS_PACKAGE_PATH}"
start_bg launch roslaunch sonarmap sonarmap.launch sonar_file:="$WORK/oculus.yaml" image_topic:=/sonarmap/oculus/image \
  frame_id:=oculus config_file:="$WORK/config.yaml" map_path:="$WORK/node_map.vdb"
wait_for_service /sonarmap_node/save_map 60 || fail "roslaunch did not start the node"
rosbag play -q -r 50 "$WORK/lakebed.bag" --wait-for-subscribers --topics /sonarmap/oculus/image /tf /tf_static >"$WORK/play.log" 2>&1 || fail "rosbag play"
wait_for_applied oculus $FRAMES || fail "node applied $applied of $FRAMES frames: $stats"
msg="$(call_trigger /sonarmap_node/save_map)" || fail "~save_map: $msg"
echo "~save_map: $msg"
"$EQUAL" "$WORK/node_map.vdb" "$WORK/offline/map.vdb" || fail "the launched node's map differs from sonarmap map's"
echo "PASS: roslaunch sonarmap sonarmap.launch on a bag == sonarmap map BAG ($FRAMES frames)"
