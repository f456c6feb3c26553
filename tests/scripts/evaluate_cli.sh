#!/usr/bin/env bash
# sonarmap evaluate end to end: the synthetic floor + box dataset (written by the gtest
# MapPipeline.SyntheticDataset), its ground truth as a simulator scene, `sonarmap map`, then
# `sonarmap evaluate` on the output directory; and bad input.
# $1 = sonarmap binary, $2 = source dir, $3 = build dir.
set -euo pipefail
SONARMAP="$1"
BUILD="$3"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

SONARMAP_MAP_TEST_DATASET="$WORK/ds" "$BUILD/tests/sonarmap_tests" --gtest_filter=MapPipeline.SyntheticDataset >/dev/null
[ -f "$WORK/ds/dataset.yaml" ] || fail "no dataset written"
# The dataset's geometry (tests/map_pipeline_test.cpp): floor z = 0, box [4, 5] × [−0.6, 0.4] × [0, 1].
mkdir -p "$WORK/ds/ground_truth"
cat > "$WORK/ds/ground_truth/scene.yaml" <<'Y'
world_frame: ENU
floor: {type: plane, z_m: 0.0, extent_m: [-20, 30, -20, 20]}
objects:
  - {name: box, type: box, centre_m: [4.5, -0.1, 0.5], size_m: [1, 1, 1]}
Y
# No pooling at this sonar's voxel-scale bins (see tests/map_pipeline_test.cpp).
printf 'preprocess: {downsample: 1}\n' > "$WORK/no_pooling.yaml"
"$SONARMAP" map "$WORK/ds" -o "$WORK/out" -c "$WORK/no_pooling.yaml" >/dev/null 2>&1 || fail "sonarmap map failed"

"$SONARMAP" evaluate "$WORK/out" --ground-truth "$WORK/ds" --json "$WORK/eval/metrics.json" \
  --open-water "above:3,-2,2,6,2,2.5" >"$WORK/report.txt" || fail "evaluate failed: $(cat "$WORK/report.txt")"
grep -q "phantom rate" "$WORK/report.txt" || fail "report lacks the phantom rate"
grep -q "box:" "$WORK/report.txt" || fail "report lacks the box"
python3 - "$WORK/eval/metrics.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
c, r, h = j["classes"], j["recall"], j["headline"]
assert j["frames"] == 61, j["frames"]
# Every occupied voxel in exactly one class; the headline ratios are those of the counts.
assert c["occupied"] > 1000 and c["surface"] + c["near"] + c["phantom"] + c["buried"] == c["occupied"], c
assert h["phantom_rate"] == c["phantom"] / (c["occupied"] - c["buried"]), (h, c)
assert h["surface_precision"] == c["surface"] / c["occupied"], (h, c)
# Line of sight can only remove surface voxels from those in view (the box hides the floor behind it).
assert r["hits"] <= r["surface_voxels"] < r["surface_voxels_in_fov"] and r["surface_voxels"] > 1000, r
assert h["recall"] == r["hits"] / r["surface_voxels"], (h, r)
# This map is clean (a noise-free synthetic sonar): no phantoms, the box found, no false object.
assert c["phantom"] == 0 and h["false_objects"] == 0 and h["objects_missed"] == 0, (c, h)
box = j["localisation"]["objects"][0]
assert box["name"] == "box" and box["found"] and abs(box["map_top_m"] - box["true_top_m"]) <= 0.3, box
pts = j["pr_curve"]["points"]
assert len(pts) == 10 and 0 < j["pr_curve"]["area"] <= 1
assert all(a["occupied"] >= b["occupied"] for a, b in zip(pts, pts[1:])), "occupied must fall with the threshold"
assert j["open_water"]["regions"][0]["name"] == "above"
print("evaluate: phantom rate %.3f surface precision %.3f recall %.3f PR-area %.3f, box error %.2f m" %
      (h["phantom_rate"], h["surface_precision"], h["recall"], j["pr_curve"]["area"], box["position_error_m"]))
PY

# A stricter threshold occupies fewer voxels.
"$SONARMAP" evaluate "$WORK/out/map.vdb" --ground-truth "$WORK/ds" --threshold 0.99 --json "$WORK/strict.json" >/dev/null
python3 - "$WORK/eval/metrics.json" "$WORK/strict.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
assert b["classes"]["occupied"] < a["classes"]["occupied"]
PY

# --identifiability: the pooling comes from run.json (downsample 1 here); every phantom, at the map's
# threshold and at each sweep threshold, gets exactly one verdict.
"$SONARMAP" evaluate "$WORK/out" --ground-truth "$WORK/ds" --threshold 0.55 --identifiability --json "$WORK/ident.json" \
  >"$WORK/ident.txt" || fail "evaluate --identifiability failed"
grep -q "identifiability" "$WORK/ident.txt" || fail "report lacks the identifiability line"
python3 - "$WORK/ident.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
i = j["identifiability"]
assert i["pooling"] == 1, i["pooling"]
def total(c): return c["free_space"] + c["silent_arc"] + c["silent_beyond_last"] + c["shared"] + c["hidden"] + c["unseen"]
assert total(i["phantoms"]) == j["classes"]["phantom"], (i["phantoms"], j["classes"])
assert len(i["sweep"]) == len(j["pr_curve"]["points"])
for s, p in zip(i["sweep"], j["pr_curve"]["points"]):
    assert total(s) == p["phantom"] and s["identifiable"] + s["unidentifiable"] == p["phantom"], (s, p)
PY

# Bad input: a message naming the problem, exit 1, no JSON.
if "$SONARMAP" evaluate "$WORK/out" --ground-truth "$WORK/nowhere" --json "$WORK/bad.json" 2>"$WORK/err.txt"; then fail "missing dataset accepted"; fi
grep -q "nowhere" "$WORK/err.txt" || fail "error does not name the dataset: $(cat "$WORK/err.txt")"
[ ! -e "$WORK/bad.json" ] || fail "JSON written despite the error"
rm "$WORK/ds/ground_truth/scene.yaml"
if "$SONARMAP" evaluate "$WORK/out" --ground-truth "$WORK/ds" 2>"$WORK/err.txt"; then fail "dataset without ground truth accepted"; fi
grep -q "scene.yaml" "$WORK/err.txt" || fail "error does not name scene.yaml: $(cat "$WORK/err.txt")"
echo "evaluate_cli: ok"
