#!/usr/bin/env bash
# sonarmap_node under overload and bad input, with a real roscore on loopback. Not timed: it asserts
# counts. sonarmap_ros_flood publishes FRAMES images as fast as roscpp sends them (far above what the
# node integrates), then every kind of bad input, then one valid frame. Asserted:
#   * every image is accounted for: pushed + lost in transport (header.seq gaps, and the seq of the
#     first image received) + rejected as bad input = images sent; every pushed frame is applied or counted as dropped (queue empty at the end);
#   * the Mapper queue never held more than mapper.queue_capacity frames, and drops were counted and
#     reported (~stats and /diagnostics);
#   * memory bounded: the node's peak RSS grew by less than 10 % of what holding every flooded
#     frame would take (FRAMES × one float image);
#   * each kind of bad input counted exactly and logged once; the node kept running and applied the
#     final valid frame.
# $1 = sonarmap, $2 = source dir, $3 = build dir. Exit 77 (skipped) without ROS.
set -euo pipefail
SONARMAP="$1"; SRC="$2"; BUILD="$3"
NODE="$BUILD/bin/sonarmap_node"; FLOOD="$BUILD/bin/sonarmap_ros_flood"
WORK="$(mktemp -d)"
source "$SRC/ros/tests/scripts/lib/roscore.sh"
ros_skip_unless_available "$NODE"
trap 'stop_all; rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; for f in "$WORK"/*.log; do echo "--- $f" >&2; tail -30 "$f" >&2; done; exit 1; }

FRAMES=3000
BEAMS=256; BINS=400
python3 - "$WORK/fls.yaml" $BEAMS $BINS <<'PY'
import sys, yaml
beams, bins = int(sys.argv[2]), int(sys.argv[3])
yaml.safe_dump({"id": "fls", "beams": beams, "range_bins": bins, "range_min_m": 0.5, "range_max_m": 20.0,
                "fov_deg": 60.0, "elevation_aperture_deg": 12.0, "intensity_bits": 8}, open(sys.argv[1], "w"))
PY
printf 'map: {voxel_size_m: 0.5}\nnavigation: {max_pose_gap_s: 100000}\nmapper: {queue_capacity: 4}\n' >"$WORK/config.yaml"

start_roscore
cat >"$WORK/node.yaml" <<YAML
config_file: $WORK/config.yaml
sonars:
  - {sonar_file: $WORK/fls.yaml, topic: /fls/image, type: image, frame_id: fls}
pose_source: pose_stamped
pose_topic: /fls/pose
subscriber_queue: 10
YAML
rosparam load "$WORK/node.yaml" /sonarmap_node
start_bg node "$NODE" __name:=sonarmap_node
wait_for_service /sonarmap_node/stats 30 || fail "node did not start"
rss_kb() { awk '/^VmRSS/ {print $2}' "/proc/$PID_node/status"; }
hwm_kb() { awk '/^VmHWM/ {print $2}' "/proc/$PID_node/status"; }
rss_start="$(rss_kb)"

"$FLOOD" "$WORK/fls.yaml" /fls/image /fls/pose $FRAMES >"$WORK/sent.json" 2>"$WORK/flood.log" || fail "flood publisher"
kill -0 "$PID_node" 2>/dev/null || fail "the node died"
for _ in $(seq 100); do
  stats="$(call_trigger /sonarmap_node/stats)" || fail "~stats"
  python3 -c 'import json, sys; s = json.loads(sys.argv[1])["sensors"]["fls"]; sys.exit(0 if s["queued"] == 0 else 1)' "$stats" && break
  sleep 0.2
done
hwm="$(hwm_kb)"
timeout 10 rostopic echo -n 1 /diagnostics >"$WORK/diagnostics.txt" 2>&1 || fail "no /diagnostics"
echo "sent: $(cat "$WORK/sent.json")"
echo "node stats: $stats"
echo "node RSS at start ${rss_start} kB, peak ${hwm} kB"

python3 - "$WORK/sent.json" "$stats" "$rss_start" "$hwm" $BEAMS $BINS "$WORK/diagnostics.txt" "$WORK/node.log" <<'PY' || fail "assertions"
import json, sys
sent = json.load(open(sys.argv[1])); s = json.loads(sys.argv[2])
rss_start, hwm, beams, bins = (int(v) for v in sys.argv[3:7])
diag = open(sys.argv[7]).read(); log = open(sys.argv[8]).read()
o, p = s["sensors"]["fls"], s["input_problems"]
errors = []
def check(cond, what):
    if not cond: errors.append(what)
received = o["pushed"] + p["size_mismatch"] + p["unknown_sensor"] + p["frame_time_backwards"]
# seq starts at 0: images lost before the first one the node received show as its first_seq.
lost = p["transport_gap"] + o["first_seq"]
check(received + lost == sent["images_sent"],
      f'images: pushed {o["pushed"]} + bad {received - o["pushed"]} + lost in transport {p["transport_gap"]} + before the first {o["first_seq"]} != sent {sent["images_sent"]}')
dropped = o["dropped_overload"] + o["dropped_pose_timeout"] + o["dropped_no_pose"]
check(o["queued"] == 0 and o["applied"] + dropped == o["pushed"], f'pushed {o["pushed"]} != applied {o["applied"]} + dropped {dropped}')
check(o["dropped_overload"] > 0, "no overload drops counted: the flood did not overload the node")
check(o["max_queued"] <= s["queue_capacity"], f'queue held {o["max_queued"]} > capacity {s["queue_capacity"]}')
for k in ("size_mismatch", "unknown_sensor", "frame_time_backwards", "bad_pose", "pose_time_backwards"):
    check(p[k] == sent[k], f'{k}: counted {p[k]}, sent {sent[k]}')
    check(log.count(f"sonarmap_node: {k}:") == 1, f'{k} logged {log.count(f"sonarmap_node: {k}:")} times, not once')
check(p["rejected"] == 0 and p["undecodable"] == 0, f'unexpected problems {p}')
# The last valid frame (after all the bad input) was applied: the node kept working.
check(o["applied"] >= 1, "nothing applied")
frame_bytes = beams * bins * 4
budget_kb = 0.10 * sent["flood_frames"] * frame_bytes / 1024
check(hwm - rss_start < budget_kb, f'peak RSS grew {hwm - rss_start} kB, budget {budget_kb:.0f} kB (10 % of holding every frame)')
check("dropped_overload" in diag and f'value: "{o["dropped_overload"]}"' in diag, "drops not in /diagnostics")
print(f'flood {sent["flood_frames"]} frames: pushed {o["pushed"]}, applied {o["applied"]}, dropped (overload) {o["dropped_overload"]}, '
      f'lost in transport {lost}, max queued {o["max_queued"]} of {s["queue_capacity"]}; '
      f'peak RSS +{hwm - rss_start} kB (budget {budget_kb:.0f} kB)')
if errors:
    print("\n".join(errors)); sys.exit(1)
PY
echo "PASS: overload and bad input counted; queue and memory bounded; node alive"
