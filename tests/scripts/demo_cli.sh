#!/usr/bin/env bash
# sonarmap demo, shrunk (the lakebed scene, 4 frames): every step runs and the report holds the map,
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
