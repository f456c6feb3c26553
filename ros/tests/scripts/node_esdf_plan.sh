#!/usr/bin/env bash
# sonarmap_node's uses of the map, with a real roscore on loopback: with ~esdf_enabled the node keeps
# the ESDF after every frame, publishes its slice on ~esdf_slice and plans on ~plan (nav_msgs/GetPlan).
# A simulated lakebed bag is played to the node (poses from tf); references:
#   * the slice must equal, voxel for voxel and bit for bit, the same layer of the esdf.vdb that
#     `sonarmap map BAG --esdf` writes for the same bag and config (read back by sonarmap_esdf_lookup);
#   * the planned path must start and end at the asked points and keep radius + margin at every point
#     sampled every half voxel, read from that same file; ~stats reports it; `sonarmap plan` on the map
#     and track.csv that ~save_map wrote finds a path between the same points;
#   * after ~save_map (map and track.csv), ~clear_map and ~load_map, the slice equals `sonarmap esdf` of
#     the saved files and the plan equals `sonarmap plan`'s, waypoint for waypoint;
#   * a goal outside the map and a start in another frame give an empty plan and the reason.
# $1 = sonarmap, $2 = source dir, $3 = build dir. Exit 77 (skipped) without ROS.
set -euo pipefail
SONARMAP="$1"; SRC="$2"; BUILD="$3"
NODE="$BUILD/bin/sonarmap_node"; LOOKUP="$BUILD/bin/sonarmap_esdf_lookup"
WORK="$(mktemp -d)"
source "$SRC/ros/tests/scripts/lib/roscore.sh"
ros_skip_unless_available "$NODE"
ROS_PYTHON="$(sed -n '1s/^#! *//p' "$(command -v rosservice)")"  # the interpreter of rosservice / rostopic
for module in nav_msgs.srv sensor_msgs.msg; do  # they decode the messages in Python
  $ROS_PYTHON -c "import $module" 2>/dev/null || { echo "skipped: Python module $module missing (scripts/setup.sh: python3-nav-msgs, python3-sensor-msgs)"; exit 77; }
done
trap 'stop_all; rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; for f in "$WORK"/*.log; do echo "--- $f" >&2; tail -20 "$f" >&2; done; exit 1; }

FRAMES=6 RADIUS=0.3 MARGIN=0.2
"$SONARMAP" simulate lakebed -o "$WORK/ds" --frames $FRAMES --seed 2 -q >/dev/null || fail "simulate"
"$SONARMAP" bag "$WORK/ds" -o "$WORK/seq.bag" >/dev/null || fail "sonarmap bag"
first_sensor_yaml "$WORK/ds/dataset.yaml" "$WORK/oculus.yaml" || fail "oculus.yaml"
printf 'map: {voxel_size_m: 0.25}\nmapper: {queue_capacity: 16}\n' >"$WORK/config.yaml"
"$SONARMAP" map "$WORK/seq.bag" -o "$WORK/offline" -c "$WORK/config.yaml" -q --no-voxels-csv --esdf \
  --image-topic /sonarmap/oculus/image --sonar "$WORK/oculus.yaml" --pose-topic /sonarmap/pose >/dev/null || fail "sonarmap map BAG --esdf"
read -r START GOAL Z < <(python3 -c "
import csv; r=list(csv.DictReader(open('$WORK/offline/track.csv')))
f=lambda p: ','.join(p[k] for k in 'xyz'); print(f(r[0]), f(r[-1]), r[0]['z'])")

start_roscore
cat >"$WORK/node.yaml" <<YAML
config_file: $WORK/config.yaml
sonars:
  - {sonar_file: $WORK/oculus.yaml, topic: /sonarmap/oculus/image, type: image, frame_id: oculus}
pose_source: tf
world_frame: world
vehicle_frame: base_link
map_path: $WORK/saved/node_map.vdb
subscriber_queue: 100
esdf_enabled: true
esdf_slice_z_m: $Z
esdf_slice_period_s: 0.2
plan: {radius_m: $RADIUS, margin_m: $MARGIN}
YAML
mkdir -p "$WORK/saved"
rosparam load "$WORK/node.yaml" /sonarmap_node
start_bg node "$NODE" __name:=sonarmap_node
wait_for_service /sonarmap_node/plan 30 || fail "node did not offer ~plan"
rosbag play -q -r 50 "$WORK/seq.bag" --wait-for-subscribers --topics /sonarmap/oculus/image /tf /tf_static >"$WORK/play.log" 2>&1 || fail "rosbag play"
wait_for_applied oculus $FRAMES || fail "node applied $applied of $FRAMES frames: $stats"
python3 -c 'import json, sys; s = json.loads(sys.argv[1]); print("node: apply mean %.1f ms, latency mean %.1f ms (ESDF kept)" % (1e3 * s["apply_mean_s"], 1e3 * s["latency_mean_s"]))' "$stats"

# The node's slice against an ESDF file: compare_slice REF.vdb WHAT
compare_slice() {
  # Published only while someone subscribes: the message rostopic gets is built after the call.
  timeout 60 rostopic echo -n 1 /sonarmap_node/esdf_slice >"$WORK/slice.yaml" 2>"$WORK/echo.log" || fail "no ~esdf_slice message"
  python3 - "$WORK/slice.yaml" "$WORK/slice_points.txt" "$WORK/slice_distances.txt" <<'PY' || fail "slice message"
import struct, sys, yaml
msg = yaml.load(open(sys.argv[1]).read().split("\n---")[0], Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
names = [f["name"] for f in msg["fields"]]
assert names == ["x", "y", "z", "distance"], names
data = bytes(msg["data"])
n = msg["width"] * msg["height"]
assert n > 0 and len(data) == n * msg["point_step"], (n, len(data))
pts = [struct.unpack_from("<4f", data, i * msg["point_step"]) for i in range(n)]
assert len({p[2] for p in pts}) == 1, "a slice at one height"
with open(sys.argv[2], "w") as f, open(sys.argv[3], "w") as g:
    for x, y, z, d in pts:
        f.write(f"{x!r} {y!r} {z!r}\n")
        g.write(f"{d!r}\n")
print(f"slice: {n} voxels, {sum(p[3] > 0 for p in pts)} with positive distance")
PY
  "$LOOKUP" "$1" <"$WORK/slice_points.txt" >"$WORK/file_distances.txt" || fail "esdf lookup"
  python3 - "$WORK/slice_distances.txt" "$WORK/file_distances.txt" "$("$LOOKUP" "$1" --layer "$Z")" "$2" <<'PY' || fail "the node's ESDF slice differs from $2"
import struct, sys
node = [float(l) for l in open(sys.argv[1])]
ref = [l.strip() for l in open(sys.argv[2])]
f32 = lambda v: struct.unpack("<f", struct.pack("<f", v))[0]
assert len(node) == int(sys.argv[3]), f"slice has {len(node)} voxels, the file's layer {sys.argv[3]}"
bad = [(a, b) for a, b in zip(node, ref) if b == "none" or f32(a) != f32(float(b))]
assert not bad, f"{len(bad)} of {len(node)} voxels differ, e.g. {bad[:3]}"
print(f"slice == {sys.argv[4]} layer: {len(node)} voxels bit for bit")
PY
}
compare_slice "$WORK/offline/esdf.vdb" "sonarmap map --esdf (incremental)"

# A plan from the first to the last track position.
xyz() { python3 -c "import sys; x, y, z = sys.argv[1].split(','); print(f'{{x: {x}, y: {y}, z: {z}}}')" "$1"; }
plan_call() {  # plan_call START GOAL FRAME → the response's waypoints, one "x y z" per line
  rosservice call /sonarmap_node/plan "{start: {header: {frame_id: '$3'}, pose: {position: $(xyz "$1")}}, goal: {header: {frame_id: world}, pose: {position: $(xyz "$2")}}, tolerance: 0.0}" |
    python3 -c 'import sys, yaml; r = yaml.safe_load(sys.stdin); [print(p["pose"]["position"]["x"], p["pose"]["position"]["y"], p["pose"]["position"]["z"]) for p in r["plan"]["poses"]]'
}
plan_call "$START" "$GOAL" world >"$WORK/path.txt" || fail "~plan call"
stats="$(call_trigger /sonarmap_node/stats)" || fail "~stats"
python3 - "$stats" "$WORK/path.txt" "$START" "$GOAL" "$WORK/samples.txt" <<'PY' || fail "plan report"
import json, math, sys
plan = json.loads(sys.argv[1])["last_plan"]
assert plan["success"], plan["message"]
path = [tuple(map(float, l.split())) for l in open(sys.argv[2])]
assert len(path) >= 2 and [list(p) for p in path] == plan["waypoints"], "the response and ~stats disagree"
start, goal = (tuple(map(float, a.split(","))) for a in sys.argv[3:5])
assert all(abs(a - b) < 1e-9 for a, b in zip(path[0] + path[-1], start + goal)), (path[0], path[-1])
length = sum(math.dist(a, b) for a, b in zip(path, path[1:]))
assert abs(length - plan["path_length_m"]) < 1e-6 and length >= plan["straight_line_length_m"] - 1e-9
assert plan["clearance_min_m"] >= plan["radius_m"] + plan["margin_m"] - 1e-9, plan
step = 0.25 / 2  # every half voxel, as the planner samples
with open(sys.argv[5], "w") as f:
    for a, b in zip(path, path[1:]):
        n = max(1, math.ceil(math.dist(a, b) / step))
        for k in range(n + 1):
            f.write(" ".join(repr(a[i] + (b[i] - a[i]) * k / n) for i in range(3)) + "\n")
print(f"plan: {len(path)} waypoints, {length:.2f} m (straight {plan['straight_line_length_m']:.2f} m), clearance min {plan['clearance_min_m']:.2f} m, {plan['expanded']} voxels expanded in {plan['planning_time_s']:.3f} s")
PY
"$LOOKUP" "$WORK/offline/esdf.vdb" <"$WORK/samples.txt" >"$WORK/sample_distances.txt" || fail "esdf lookup"
python3 - "$WORK/sample_distances.txt" "$RADIUS" "$MARGIN" <<'PY' || fail "the path leaves the valid space"
import sys
need = float(sys.argv[2]) + float(sys.argv[3])
d = [l.strip() for l in open(sys.argv[1])]
bad = [v for v in d if v == "none" or float(v) < need - 1e-6]
assert d and not bad, f"{len(bad)} of {len(d)} samples below {need} m: {bad[:5]}"
print(f"path: {len(d)} samples, every one >= radius + margin = {need} m in sonarmap map --esdf's field")
PY

# ~save_map writes the track beside the map. After ~clear_map and ~load_map the node's ESDF is the
# batch field of the saved map and track: its slice equals `sonarmap esdf` of them, and its plan is
# `sonarmap plan`'s, waypoint for waypoint.
call_trigger /sonarmap_node/save_map >/dev/null || fail "~save_map"
[ -s "$WORK/saved/track.csv" ] || fail "~save_map wrote no track.csv"
"$SONARMAP" esdf "$WORK/saved/node_map.vdb" -o "$WORK/batch.vdb" >/dev/null || fail "sonarmap esdf on the node's saved map and track"
"$SONARMAP" plan "$WORK/saved/node_map.vdb" --start "$START" --goal "$GOAL" --radius $RADIUS --margin $MARGIN -o "$WORK/p.json" >/dev/null ||
  fail "sonarmap plan on the node's saved map and track"
call_trigger /sonarmap_node/clear_map >/dev/null || fail "~clear_map"
call_trigger /sonarmap_node/load_map >/dev/null || fail "~load_map"
compare_slice "$WORK/batch.vdb" "sonarmap esdf (batch) of the saved map and track"
plan_call "$START" "$GOAL" world >"$WORK/path_loaded.txt" || fail "~plan call after ~load_map"
python3 - "$WORK/path_loaded.txt" "$WORK/p.json" <<'PY' || fail "the node's plan after ~load_map differs from sonarmap plan's"
import json, sys
node = [tuple(map(float, l.split())) for l in open(sys.argv[1])]
cli = [tuple(w) for w in json.load(open(sys.argv[2]))["waypoints"]]
assert len(node) == len(cli) and all(abs(a - b) < 1e-9 for p, q in zip(node, cli) for a, b in zip(p, q)), (node, cli)
print(f"plan after ~load_map == sonarmap plan: {len(node)} waypoints")
PY

# No path, and a request in another frame: empty plans with the reason.
plan_call "$START" 10000,0,0 world >"$WORK/none.txt" || fail "~plan call (outside)"
[ ! -s "$WORK/none.txt" ] || fail "a plan to a goal outside the map"
call_trigger /sonarmap_node/stats | python3 -c 'import json, sys; p = json.load(sys.stdin)["last_plan"]; assert not p["success"] and "outside the map" in p["message"], p' ||
  fail "no-path report"
plan_call "$START" "$GOAL" map >"$WORK/frame.txt" || fail "~plan call (frame)"
[ ! -s "$WORK/frame.txt" ] || fail "a plan in another frame"
call_trigger /sonarmap_node/stats | python3 -c 'import json, sys; p = json.load(sys.stdin)["last_plan"]; assert "must be in world" in p["message"], p' ||
  fail "frame report"
kill -0 "$PID_node" 2>/dev/null || fail "the node died"
echo "PASS: ~esdf_slice == sonarmap map --esdf and, after ~load_map, == sonarmap esdf; ~plan keeps its clearance and, after ~load_map, == sonarmap plan; no path and wrong frame reported"
