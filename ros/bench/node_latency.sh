#!/usr/bin/env bash
# The node's latency per frame and its publishing time on a simulated lakebed, with a real roscore on
# loopback (a measurement, not a test; figures in docs/ros.md):
#   bash ros/bench/node_latency.sh [BUILD_DIR=build] [FRAMES=30] [RATE=50] [VOXEL=0.1]
# The dataset is written as a bag, played with `rosbag play -r RATE` to sonarmap_node (poses from /tf)
# while a subscriber takes the incremental cloud and markers; at the end ~stats is printed: latency
# push → applied by stage (queued, prepare, wait for the bracketing pose, apply), the incremental
# publish time and its changed blocks, and the full resend time (a second subscriber joins at the end).
# SUBSCRIBERS=0: nobody subscribes to the map topics (the node then builds no map messages).
set -euo pipefail
SRC="$(cd "$(dirname "$0")/../.." && pwd)"
BUILD="$(cd "${1:-$SRC/build}" && pwd)"; FRAMES="${2:-30}"; RATE="${3:-50}"; VOXEL="${4:-0.1}"
SONARMAP="$BUILD/bin/sonarmap"; NODE="$BUILD/bin/sonarmap_node"
WORK="$(mktemp -d)"
source "$SRC/ros/tests/scripts/lib/roscore.sh"
ros_skip_unless_available "$NODE"
trap 'stop_all; [ -n "${KEEP:-}" ] || rm -rf "$WORK"' EXIT

"$SONARMAP" simulate lakebed -o "$WORK/ds" --frames "$FRAMES" --seed 2 -q >/dev/null
"$SONARMAP" bag "$WORK/ds" -o "$WORK/seq.bag" >/dev/null
first_sensor_yaml "$WORK/ds/dataset.yaml" "$WORK/oculus.yaml"
printf 'map: {voxel_size_m: %s}\nmapper: {queue_capacity: %s}\n' "$VOXEL" "$((FRAMES + 1))" >"$WORK/config.yaml"
start_roscore
cat >"$WORK/node.yaml" <<YAML
config_file: $WORK/config.yaml
sonars:
  - {sonar_file: $WORK/oculus.yaml, topic: /sonarmap/oculus/image, type: image, frame_id: oculus}
pose_source: tf
subscriber_queue: 100
YAML
rosparam load "$WORK/node.yaml" /sonarmap_node
start_bg node "$NODE" __name:=sonarmap_node
wait_for_service /sonarmap_node/stats 30
SUBSCRIBERS="${SUBSCRIBERS:-1}"
if [ "$SUBSCRIBERS" = 1 ]; then
  start_bg updates rostopic hz /sonarmap_node/occupied_updates
  start_bg markers rostopic hz /sonarmap_node/markers
fi
sleep 2
rosbag play -q -r "$RATE" "$WORK/seq.bag" --wait-for-subscribers --topics /sonarmap/oculus/image /tf /tf_static >"$WORK/play.log" 2>&1
wait_for_applied oculus "$FRAMES" 300 || echo "node applied $applied of $FRAMES frames" >&2
sleep 1
resends() { call_trigger /sonarmap_node/stats | python3 -c 'import json, sys; print(json.load(sys.stdin)["full_resends"])'; }
before="$(resends)"
[ "$SUBSCRIBERS" = 1 ] && start_bg full rostopic hz /sonarmap_node/occupied  # a subscriber joins: one full resend of the whole map
[ "$SUBSCRIBERS" = 1 ] && for _ in $(seq 20); do [ "$(resends)" -gt "$before" ] && break; sleep 0.5; done
stats="$(call_trigger /sonarmap_node/stats)"
python3 - "$stats" <<'PY'
import json, sys
s = json.loads(sys.argv[1]); o = s["sensors"]["oculus"]
ms = lambda k: f"{s[k] * 1e3:.1f} ms"
dropped = o["dropped_overload"] + o["dropped_pose_timeout"] + o["dropped_no_pose"]
print(f'frames applied {o["applied"]} of {o["pushed"]} pushed (dropped {dropped}), resident blocks {s["resident_blocks"]}')
print(f'latency push -> applied: mean {ms("latency_mean_s")}, max {ms("latency_max_s")}; stage means: queued {ms("queued_mean_s")}, '
      f'prepare {ms("prepare_mean_s")}, wait {ms("wait_mean_s")}, apply {ms("apply_mean_s")}')
print(f'incremental publish: {s["published_updates"]} updates, mean {ms("update_publish_mean_s")}, max {ms("update_publish_max_s")}, '
      f'{s["update_blocks_mean"]:.0f} changed blocks per update')
print(f'full resend: {s["full_resends"]} resends, max {ms("full_publish_max_s")}')
PY
