#!/usr/bin/env bash
# sonarmap map --esdf / esdf / plan on the synthetic dataset of MapPipeline.SyntheticDataset, and bad
# input (radius <= 0, endpoints outside the map or in unknown space, a file that is not a map).
# $1 = sonarmap binary, $2 = source dir, $3 = build dir.
set -euo pipefail
SONARMAP="$1"
BUILD="$3"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
source "$2/tests/scripts/lib/expect_error.sh"

SONARMAP_MAP_TEST_DATASET="$WORK/ds" "$BUILD/tests/sonarmap_tests" --gtest_filter=MapPipeline.SyntheticDataset >/dev/null
"$SONARMAP" map "$WORK/ds" -o "$WORK/out" --esdf -q >"$WORK/map.txt"
for f in map.vdb esdf.vdb track.csv; do [ -s "$WORK/out/$f" ] || fail "missing $f"; done
grep -q "ESDF updated after every frame" "$WORK/map.txt" || fail "map --esdf did not report the incremental ESDF"

# The batch ESDF of the map file, with a slice.
Z=$(python3 -c "import csv; r=list(csv.DictReader(open('$WORK/out/track.csv'))); print(r[0]['z'])")
"$SONARMAP" esdf "$WORK/out/map.vdb" -o "$WORK/e.vdb" --slice-z "$Z" --png "$WORK/slice.png" >/dev/null
[ -s "$WORK/e.vdb" ] && [ -s "$WORK/slice.png" ] || fail "esdf outputs missing"
expect_error "--slice-z" "$SONARMAP" esdf "$WORK/out/map.vdb" -o "$WORK/e2.vdb" --png "$WORK/s2.png"
expect_error "outside the ESDF" "$SONARMAP" esdf "$WORK/out/map.vdb" -o "$WORK/e2.vdb" --slice-z 1e5 --png "$WORK/s2.png"
[ ! -e "$WORK/e2.vdb" ] || fail "a failed esdf left its output"

# A plan from the first to the last track point (both on the track, so valid).
read -r START GOAL < <(python3 -c "
import csv; r=list(csv.DictReader(open('$WORK/out/track.csv')))
f=lambda p: ','.join(p[k] for k in 'xyz'); print(f(r[0]), f(r[-1]))")
"$SONARMAP" plan "$WORK/out/map.vdb" --start "$START" --goal "$GOAL" --radius 0.3 -o "$WORK/p.json" --csv "$WORK/w.csv" >/dev/null \
  || fail "plan along the track failed"
python3 - "$WORK/p.json" "$WORK/w.csv" <<'PY'
import csv, json, sys
p = json.load(open(sys.argv[1]))
assert p["success"] is True, p["message"]
assert p["path_length_m"] >= p["straight_line_length_m"] - 1e-9
assert p["clearance_m"]["min"] >= p["radius_m"] + p["margin_m"] - 1e-9, p["clearance_m"]
assert p["clearance_m"]["mean"] >= p["clearance_m"]["min"]
rows = list(csv.DictReader(open(sys.argv[2])))
assert len(rows) == len(p["waypoints"]) >= 2
PY

# Bad input: clear errors, non-zero exit, no output.
expect_error "--radius" "$SONARMAP" plan "$WORK/out/map.vdb" --start "$START" --goal "$GOAL" --radius 0 -o "$WORK/bad.json"
expect_error "--radius" "$SONARMAP" plan "$WORK/out/map.vdb" --start "$START" --goal "$GOAL" --radius -1 -o "$WORK/bad.json"
expect_error "start (10000,0,0): outside the map" "$SONARMAP" plan "$WORK/out/map.vdb" --start 10000,0,0 --goal "$GOAL" --radius 0.3 -o "$WORK/bad.json"
expect_error "expected x,y,z" "$SONARMAP" plan "$WORK/out/map.vdb" --start 1,2 --goal "$GOAL" --radius 0.3 -o "$WORK/bad.json"
# Without the track the start is where the sonar never looked: no block of the map there.
expect_error "outside the map" \
  "$SONARMAP" plan "$WORK/out/map.vdb" --no-track --start "$START" --goal "$GOAL" --radius 0.3 -o "$WORK/bad.json"
echo "not a map" >"$WORK/fake.vdb"
expect_error "fake.vdb" "$SONARMAP" plan "$WORK/fake.vdb" --start "$START" --goal "$GOAL" --radius 0.3 -o "$WORK/bad.json"
expect_error "fake.vdb" "$SONARMAP" esdf "$WORK/fake.vdb" -o "$WORK/bad.vdb"
[ ! -e "$WORK/bad.json" ] && [ ! -e "$WORK/bad.vdb" ] || fail "a failed command left its output"
echo "esdf/plan CLI ok"
