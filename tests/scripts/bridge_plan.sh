#!/usr/bin/env bash
# The bridge acceptance plan of docs/esdf_planning.md, shrunk: 20 frames per sonar, 0.5 m voxels (so
# the margin is one voxel diagonal, 0.9 m). Both sonars: the planner must find the passage between
# pylons 4 and 5 over the berm, and the path's true clearance to the simulator's geometry must be
# >= R = 0.5 m at every half voxel. $1 = sonarmap binary, $2 = source dir, $3 = build dir.
set -euo pipefail
SONARMAP="$1"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
"$SONARMAP" simulate bridge -o "$WORK/ds" --frames 20 >/dev/null
# 16-bit sonars: the 8-bit floor threshold scaled (configs/experiments/bridge_0.1m.yaml).
printf 'preprocess: {floor_threshold: 7710}\nmap: {voxel_size_m: 0.5}\n' >"$WORK/c.yaml"
"$SONARMAP" map "$WORK/ds" -o "$WORK/out" -c "$WORK/c.yaml" -q >/dev/null
"$SONARMAP" plan "$WORK/out/map.vdb" --start 30,8,-3 --goal 75,4.5,-3.5 --radius 0.5 --margin 0.9 \
  -o "$WORK/p.json" --ground-truth "$WORK/ds" >/dev/null || fail "no plan through the bridge passage"
python3 - "$WORK/p.json" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))
assert p["success"], p["message"]
t = p["true_clearance_m"]
assert t["inside_solid"] == 0 and t["min"] >= p["radius_m"], t
# The path crosses the pylon line (x = 62) between pylons 4 (y = 0) and 5 (y = 12.5).
w = p["waypoints"]
for a, b in zip(w, w[1:]):
    if (a[0] - 62) * (b[0] - 62) <= 0 and a[0] != b[0]:
        y = a[1] + (b[1] - a[1]) * (62 - a[0]) / (b[0] - a[0])
        assert 0.9 + 0.5 <= y <= 12.5 - 0.9 - 0.5, y
print("bridge plan: %.2f m (straight %.2f m), true clearance min %.2f m" % (p["path_length_m"], p["straight_line_length_m"], t["min"]))
PY
