#!/usr/bin/env bash
# Pylon-localisation regression on a reduced bridge run (source B's scene, Table 8): simulate 20 of the
# 62 frames (both sonars), map at 1 m voxels (B's grid is 1 × 1 × 0.5 m; the map has cubic voxels) with
# the pre-issue-9 front end and a raw floor tuned to these 16-bit images (30·257 = 7710: a TUNED
# config, not the defaults), evaluate, and require every pylon in view to be found with a mean
# horizontal error below source B's, and the horizontal + vertical map to keep the water above the
# berm freer than the horizontal sonar alone (B's point). Then the defaults on the same data: they
# need no raw number, and must beat the raw floor they replaced (30, which marks the 16-bit field of
# view occupied). The defaults' own pylon figures are in docs/detection.md §7 (not yet at the target).
# $1 = sonarmap binary, $2 = source dir, $3 = build dir. Small enough for CI under ASan.
set -euo pipefail
SONARMAP="$1"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$SONARMAP" simulate bridge -o "$WORK/ds" --frames 20 --seed 1 -q >/dev/null || fail "simulate failed"
cat >"$WORK/1m.yaml" <<'Y'
map: {voxel_size_m: 1.0}
preprocess: {detector: floor, floor_threshold: 7710, detect_before_pooling: true, pooling: percentile}
model: {combination: log_odds_sum, silent_beams: max_range}
integrator: {max_free_log_odds_per_frame: 0, elevation_attribution: false}
Y
printf 'map: {voxel_size_m: 1.0}\n' >"$WORK/1m_defaults.yaml"
printf 'map: {voxel_size_m: 1.0}\npreprocess: {detector: floor, floor_threshold: 30, detect_before_pooling: true, pooling: percentile}\n' \
  >"$WORK/1m_floor30.yaml"
# horizontal-only copy of the dataset
mkdir -p "$WORK/h"
cp "$WORK/ds/dataset.yaml" "$WORK/ds/poses.csv" "$WORK/h/"
ln -s "$WORK/ds/images" "$WORK/h/images"; ln -s "$WORK/ds/ground_truth" "$WORK/h/ground_truth"
awk -F, 'NR == 1 || $2 == "horizontal"' "$WORK/ds/frames.csv" >"$WORK/h/frames.csv"
OW=(--open-water "gap_4_5:61,2.1,-8,63,10.4,-1" --open-water "above_berm:47,3,-4,59,9.5,-1")
for d in ds h; do
  "$SONARMAP" map "$WORK/$d" -o "$WORK/out_$d" -c "$WORK/1m.yaml" -q >/dev/null || fail "map $d failed"
  "$SONARMAP" evaluate "$WORK/out_$d" --ground-truth "$WORK/$d" --json "$WORK/$d.json" "${OW[@]}" >"$WORK/$d.txt" \
    || fail "evaluate $d failed: $(cat "$WORK/$d.txt")"
done
for c in defaults floor30; do
  "$SONARMAP" map "$WORK/ds" -o "$WORK/out_$c" -c "$WORK/1m_$c.yaml" -q --no-voxels-csv >/dev/null || fail "map $c failed"
  "$SONARMAP" evaluate "$WORK/out_$c" --ground-truth "$WORK/ds" --json "$WORK/$c.json" -q >"$WORK/$c.txt" \
    || fail "evaluate $c failed: $(cat "$WORK/$c.txt")"
done

python3 - "$WORK/ds.json" "$WORK/h.json" "$WORK/defaults.json" "$WORK/floor30.json" <<'PY'
import json, sys
both, horiz, defaults, floor30 = (json.load(open(p)) for p in sys.argv[1:5])
L = both["localisation"]
h = both["headline"]
print(f'bridge 20 frames, 1 m: phantom rate {h["phantom_rate"]:.3f}, surface precision {h["surface_precision"]:.3f}, '
      f'buried {h["buried_fraction"]:.3f}, recall {h["recall"]:.3f}, false objects {h["false_objects"]}')
print(f'bridge 20 frames, 1 m: pylons found {L["found"]}/{len(L["objects"])}, mean error {L["mean_error_m"]}, '
      f'max {L["max_error_m"]}, missing {L["missing"]} (in view: {L["in_view"]}, missing of those: {L["missing_in_view"]})')
berm = {r["name"]: r for r in both["open_water"]["regions"]}["above_berm"]["fraction"]
berm_h = {r["name"]: r for r in horiz["open_water"]["regions"]}["above_berm"]["fraction"]
print(f'above-berm false occupancy: both {berm}, horizontal only {berm_h}')
# Measured at this size (seed 1, tuned config): 6 of 7 found (pylon_1 is never in line of sight),
# mean error 0.93 m, max 1.42 m; above the berm 0.071 (both) vs 0.262 (horizontal only). Defaults
# (elevation attribution on, docs/detection.md §8): phantom rate 0.525 and 6 of 6 pylons found (0.532
# with attribution off), against 0.875 for the raw floor 30.
errors = []
if L["found"] < 6: errors.append(f'only {L["found"]} pylons found (< 6)')
if L["in_view"] < 6: errors.append(f'only {L["in_view"]} pylons in line of sight (< 6)')
if L["missing_in_view"]: errors.append(f'pylons in view but not found: {L["missing_in_view"]}')
# Truth-free localisation (segments of the map, matched afterwards): at B's own 1 m grid it must beat
# B's Table 8 mean of 1.8 m. (A pylon seen from one side only has its centroid in front of the axis:
# an arc of radius 0.9 m has its centroid 0.57 m in front; at 1 m voxels add up to half a voxel.)
if L["mean_error_m"] is None or L["mean_error_m"] > 1.8: errors.append(f'mean error {L["mean_error_m"]} > 1.8 m (source B)')
if berm is None or berm_h is None or not berm < berm_h: errors.append("both sonars do not beat horizontal alone above the berm")
d, f = defaults["headline"], floor30["headline"]
dc, fc = defaults["classes"], floor30["classes"]
print(f'defaults: phantom rate {d["phantom_rate"]:.3f}, occupied {dc["occupied"]}, pylons found {defaults["localisation"]["found"]}; '
      f'raw floor 30: phantom rate {f["phantom_rate"]:.3f}, occupied {fc["occupied"]}')
if not d["phantom_rate"] < f["phantom_rate"]: errors.append(f'defaults phantom rate {d["phantom_rate"]} not below raw floor 30\'s {f["phantom_rate"]}')
if not dc["occupied"] < fc["occupied"]: errors.append("the defaults occupy no less than the raw floor 30")
if errors: sys.exit("FAIL: " + "; ".join(errors))
PY
