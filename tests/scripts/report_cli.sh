#!/usr/bin/env bash
# sonarmap report / view on a small lakebed run: the report is one self-contained HTML file (its data
# and page script embedded, no external reference), view serves it on 127.0.0.1, and bad input is a
# clear error with a non-zero exit and no report left behind.
# $1 = sonarmap binary, $2 = source dir, $3 = build dir.
set -euo pipefail
SONARMAP="$1"; SRC="$2"
WORK="$(mktemp -d)"
trap 'kill "${VIEW_PID:-}" 2>/dev/null || true; rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$SONARMAP" simulate lakebed -o "$WORK/ds" --frames 4 -q >/dev/null
"$SONARMAP" map "$WORK/ds" -o "$WORK/m" -q >/dev/null
"$SONARMAP" evaluate "$WORK/m" --ground-truth "$WORK/ds" --json "$WORK/m/evaluation.json" >/dev/null
"$SONARMAP" report "$WORK/m" --dataset "$WORK/ds" --max-cells 5000 >/dev/null || fail "report failed"
R="$WORK/m/report.html"
[ -s "$R" ] || fail "no report.html"
python3 - "$R" <<'PY' || fail "report content"
import json, re, sys
html = open(sys.argv[1], encoding="utf-8").read()
m = re.search(r'<script id="sonarmap-data" type="application/json">(.*?)</script>', html, re.S)
assert m, "no embedded data"
d = json.loads(m.group(1))
assert d["summary"]["frames"] == 4, d["summary"]["frames"]
assert d["voxels"]["shown"] <= 5000 and d["voxels"]["shown"] > 0, d["voxels"]
assert d["voxels"]["coarsening"] >= 1
assert d["voxels"]["total_occupied"] >= d["voxels"]["shown"]
assert len(d["slices"]) >= 1 and len(d["frames"]) >= 2 and len(d["tensor"]) >= 1, "images missing"
assert len(d["track"]) >= 2 and d["quality"] is not None
# Self-contained: nothing loaded from elsewhere (no src=/href= to files or the network).
assert not re.search(r'<script[^>]+src=', html), "external script"
assert not re.search(r'<link[^>]+href=', html), "external stylesheet"
assert "http://" not in html.split('<script id="sonarmap-data"')[0]
PY

# --learned-model adds each sample frame's Bayesian image (a model calibrated on the run's own images:
# only its size matters here); a model for another image size is refused, naming both.
mkdir -p "$WORK/imgs" && cp "$WORK"/ds/images/*/*.png "$WORK/imgs/"
"$SONARMAP" calibrate --noise "$WORK/imgs" --objects "$WORK/imgs" --cell 8,8 -o "$WORK/model.json" >/dev/null
"$SONARMAP" report "$WORK/m" --dataset "$WORK/ds" --learned-model "$WORK/model.json" -o "$WORK/r_learned.html" >/dev/null \
  || fail "report --learned-model failed"
[ "$(grep -o ': Bayesian image' "$WORK/r_learned.html" | wc -l)" -ge 2 ] || fail "no Bayesian images in the report"
"$SONARMAP" calibrate --noise "$SRC/tests/data/didson_hull/background" --objects "$SRC/tests/data/didson_hull/background" \
  -o "$WORK/didson_model.json" >/dev/null
if "$SONARMAP" report "$WORK/m" --dataset "$WORK/ds" --learned-model "$WORK/didson_model.json" -o "$WORK/r_bad.html" 2>"$WORK/err.txt"; then
  fail "a model for another image size was accepted"
fi
grep -q "didson_model.json: model is for" "$WORK/err.txt" || fail "unclear error: $(cat "$WORK/err.txt")"
[ ! -e "$WORK/r_bad.html" ] || fail "a report was left behind after an error"

# view: serves the report on loopback, answers a fixed number of requests, then exits 0.
"$SONARMAP" view "$WORK/m" --port 0 --max-requests 2 >"$WORK/view.txt" &
VIEW_PID=$!
for _ in $(seq 50); do grep -q http "$WORK/view.txt" 2>/dev/null && break; sleep 0.1; done
URL="$(grep -o 'http://127.0.0.1:[0-9]*/report.html' "$WORK/view.txt")" || fail "view printed no URL"
python3 - "$URL" "$R" <<'PY' || fail "view did not serve the report"
import sys, urllib.request, urllib.error
body = urllib.request.urlopen(sys.argv[1], timeout=10).read()
assert body == open(sys.argv[2], "rb").read(), "served bytes differ from report.html"
try:
    urllib.request.urlopen(sys.argv[1].replace("report.html", "../../etc/passwd"), timeout=10)
    raise SystemExit("served a file outside the folder")
except urllib.error.HTTPError as e:
    assert e.code == 404, e.code
PY
wait "$VIEW_PID" || fail "view exited non-zero"
VIEW_PID=

# Bad input: a folder that is not a mapping run.
mkdir "$WORK/empty"
if "$SONARMAP" report "$WORK/empty" 2>"$WORK/err.txt"; then fail "report of an empty folder succeeded"; fi
grep -q "map.vdb: missing" "$WORK/err.txt" || fail "unclear error: $(cat "$WORK/err.txt")"
[ ! -e "$WORK/empty/report.html" ] || fail "a report was left behind"
echo "report_cli: ok"
