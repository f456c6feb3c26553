#!/usr/bin/env bash
# sonarmap_node against `sonarmap map` on the same data, with a real roscore on loopback: a simulated
# lakebed sequence is written as a bag (images, PoseStamped, /tf), played back with `rosbag play` to
# the node (poses from tf), ~save_map is called, and the saved map must equal — voxel for voxel,
# bit for bit — the map of `sonarmap map BAG` (same config, same bag, poses from the PoseStamped
# topic, which carries the same poses as /tf). Then ~clear_map and ~load_map round-trip the map.
# $1 = sonarmap, $2 = source dir, $3 = build dir. Exit 77 (skipped) without ROS.
set -euo pipefail
SONARMAP="$1"; SRC="$2"; BUILD="$3"
NODE="$BUILD/bin/sonarmap_node"; EQUAL="$BUILD/bin/sonarmap_map_equal"
WORK="$(mktemp -d)"
source "$SRC/ros/tests/scripts/lib/roscore.sh"
ros_skip_unless_available "$NODE"
trap 'stop_all; rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; for f in "$WORK"/*.log; do echo "--- $f" >&2; tail -20 "$f" >&2; done; exit 1; }

FRAMES=6
"$SONARMAP" simulate lakebed -o "$WORK/ds" --frames $FRAMES --seed 2 -q >/dev/null || fail "simulate"
"$SONARMAP" bag "$WORK/ds" -o "$WORK/seq.bag" >/dev/null || fail "sonarmap bag"
first_sensor_yaml "$WORK/ds/dataset.yaml" "$WORK/oculus.yaml" || fail "oculus.yaml"
# Coarse voxels keep the test small; the queue holds every frame so that nothing is dropped.
printf 'map: {voxel_size_m: 0.25}\nmapper: {queue_capacity: 16}\n' >"$WORK/config.yaml"

"$SONARMAP" map "$WORK/seq.bag" -o "$WORK/offline" -c "$WORK/config.yaml" -q --no-voxels-csv \
  --image-topic /sonarmap/oculus/image --sonar "$WORK/oculus.yaml" --pose-topic /sonarmap/pose >/dev/null || fail "sonarmap map BAG"

start_roscore
cat >"$WORK/node.yaml" <<YAML
config_file: $WORK/config.yaml
sonars:
  - {sonar_file: $WORK/oculus.yaml, topic: /sonarmap/oculus/image, type: image, frame_id: oculus}
pose_source: tf
world_frame: world
vehicle_frame: base_link
map_path: $WORK/node_map.vdb
subscriber_queue: 100
YAML
rosparam load "$WORK/node.yaml" /sonarmap_node
start_bg node "$NODE" __name:=sonarmap_node
wait_for_service /sonarmap_node/save_map 30 || fail "node did not start"
# The lakebed frames are 25 s apart; play them 50 times faster than recorded.
rosbag play -q -r 50 "$WORK/seq.bag" --wait-for-subscribers --topics /sonarmap/oculus/image /tf /tf_static >"$WORK/play.log" 2>&1 || fail "rosbag play"

wait_for_applied oculus $FRAMES || fail "node applied $applied of $FRAMES frames: $stats"
echo "node stats: $stats"
python3 - "$stats" <<'PY' || fail "counters"
import json, sys
s = json.loads(sys.argv[1])
o = s["sensors"]["oculus"]
bad = {k: v for k, v in s["input_problems"].items() if v}
assert o["dropped_overload"] == 0 and o["dropped_pose_timeout"] == 0 and o["dropped_no_pose"] == 0, o
assert not bad, bad
PY
msg="$(call_trigger /sonarmap_node/save_map)" || fail "~save_map: $msg"
echo "~save_map: $msg"
"$EQUAL" "$WORK/node_map.vdb" "$WORK/offline/map.vdb" || fail "the node's map differs from sonarmap map's"

# clear → an empty map saved; load → the same map again.
call_trigger /sonarmap_node/clear_map >/dev/null || fail "~clear_map"
rosparam set /sonarmap_node/map_path "$WORK/cleared.vdb"
call_trigger /sonarmap_node/save_map >/dev/null || fail "~save_map after clear"
"$SONARMAP" info "$WORK/cleared.vdb" | grep -Eq 'observed voxels +0$' || fail "cleared map is not empty: $("$SONARMAP" info "$WORK/cleared.vdb")"
rosparam set /sonarmap_node/map_path "$WORK/node_map.vdb"
call_trigger /sonarmap_node/load_map >/dev/null || fail "~load_map"
rosparam set /sonarmap_node/map_path "$WORK/reloaded.vdb"
call_trigger /sonarmap_node/save_map >/dev/null || fail "~save_map after load"
"$EQUAL" "$WORK/reloaded.vdb" "$WORK/offline/map.vdb" || fail "load_map did not restore the map"
echo "PASS: node map == sonarmap map ($FRAMES frames); clear and load round-trip"
