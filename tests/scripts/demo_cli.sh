#!/usr/bin/env bash
# sonarmap demo, shrunk (the lakebed scene, 4 frames; then the default bridge, 3 pings): every step runs and the report holds the map,
# the ESDF slice, the planned route and the evaluation. The full bridge demo is the quick start.
# $1 = sonarmap binary, $2 = source dir, $3 = build dir.
set -euo pipefail
SONARMAP="$1"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
"$SONARMAP" demo -o "$WORK/d" --scenario lakebed --frames 4 >"$WORK/out.txt" 2>"$WORK/err.txt" \
  || fail "demo failed: $(cat "$WORK/err.txt")"
grep -q "demo finished" "$WORK/out.txt" || fail "no final line"
for f in report.html map/map.vdb map/esdf.vdb map/esdf_slice.png map/path.json map/evaluation.json map/track.csv; do
  [ -s "$WORK/d/$f" ] || fail "missing $f"
done
python3 - "$WORK/d/report.html" "$WORK/d/map/path.json" <<'PY'
import json, re, sys
html = open(sys.argv[1], encoding="utf-8").read()
d = json.loads(re.search(r'<script id="sonarmap-data" type="application/json">(.*?)</script>', html, re.S).group(1))
plan = json.load(open(sys.argv[2]))
assert d["plan"] is not None and d["plan"]["radius_m"] == 0.5, d["plan"]
assert any("ESDF" in s["label"] for s in d["slices"]), [s["label"] for s in d["slices"]]
if plan["success"]:
    assert len(d["path"]) == len(plan["waypoints"]) >= 2
assert d["quality"] is not None and d["quality"]["headline"], "no evaluation in the report"
print("demo: plan success", plan["success"], "length", plan.get("path_length_m"))
PY
# In a pipe the demo prints its steps on stderr and nothing else there.
grep -q "^\[6/6\] writing the report" "$WORK/err.txt" || fail "step lines missing: $(cat "$WORK/err.txt")"

# The default scene is the bridge, mapped at the demo's 0.25 m (its 0.1 m default needs ~6 GB): the
# voxel edge is in DIR/map_config.yaml, and the run really used it. Shrunk to 3 pings per sonar.
"$SONARMAP" demo -o "$WORK/b" --frames 3 -q >"$WORK/bout.txt" 2>"$WORK/berr.txt" \
  || fail "bridge demo failed: $(cat "$WORK/berr.txt")"
# --quiet: the final line only, nothing on stderr.
grep -q "^demo finished" "$WORK/bout.txt" || fail "bridge demo: no final line"
[ "$(wc -l <"$WORK/bout.txt")" -eq 1 ] || fail "-q printed more than the final line: $(cat "$WORK/bout.txt")"
[ ! -s "$WORK/berr.txt" ] || fail "-q printed on stderr: $(cat "$WORK/berr.txt")"
grep -q "voxel_size_m: 0.25" "$WORK/b/map_config.yaml" || fail "map_config.yaml: $(cat "$WORK/b/map_config.yaml")"
python3 - "$WORK/b/map/run.json" "$WORK/b/dataset/dataset.yaml" <<'PY'
import json, sys
run = json.load(open(sys.argv[1]))
def find(d, key):
    if isinstance(d, dict):
        for k, v in d.items():
            if k == key: return v
            r = find(v, key)
            if r is not None: return r
    if isinstance(d, list):
        for v in d:
            r = find(v, key)
            if r is not None: return r
vs = find(run, "voxel_size_m")
assert vs == 0.25, vs
ids = open(sys.argv[2]).read()
assert "id: horizontal" in ids and "id: vertical" in ids, "the bridge has both sonars"
print("bridge demo: voxel", vs)
PY
# A negative voxel is refused by name.
if "$SONARMAP" demo -o "$WORK/n" --voxel -1 >/dev/null 2>"$WORK/nerr.txt"; then fail "--voxel -1 accepted"; fi
grep -q -- "--voxel" "$WORK/nerr.txt" || fail "--voxel error does not name the option: $(cat "$WORK/nerr.txt")"
