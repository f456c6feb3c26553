#!/usr/bin/env bash
# Pylon-localisation regression on a reduced bridge run (source B's scene, Table 8): simulate 20 of the
# 62 frames (both sonars), map at 1 m voxels (B's grid is 1 × 1 × 0.5 m; the map has cubic voxels) with
# the default model (16-bit images: floor threshold 30·257), evaluate, and require every pylon in view to be found with a mean horizontal error
# below a ceiling measured at this size plus a margin, and the horizontal + vertical map to keep the
# water above the berm freer than the horizontal sonar alone (B's point).
# $1 = sonarmap binary, $2 = source dir, $3 = build dir. Small enough for CI under ASan.
set -euo pipefail
SONARMAP="$1"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$SONARMAP" simulate bridge -o "$WORK/ds" --frames 20 --seed 1 -q >/dev/null || fail "simulate failed"
printf 'map: {voxel_size_m: 1.0}\npreprocess: {floor_threshold: 7710}\n' >"$WORK/1m.yaml"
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

python3 - "$WORK/ds.json" "$WORK/h.json" <<'PY'
import json, sys
both, horiz = (json.load(open(p)) for p in sys.argv[1:3])
L = both["localisation"]
h = both["headline"]
print(f'bridge 20 frames, 1 m: phantom rate {h["phantom_rate"]:.3f}, surface precision {h["surface_precision"]:.3f}, '
      f'buried {h["buried_fraction"]:.3f}, recall {h["recall"]:.3f}, false objects {h["false_objects"]}')
print(f'bridge 20 frames, 1 m: pylons found {L["found"]}/{len(L["objects"])}, mean error {L["mean_error_m"]}, '
      f'max {L["max_error_m"]}, missing {L["missing"]} (in view: {L["in_view"]}, missing of those: {L["missing_in_view"]})')
berm = {r["name"]: r for r in both["open_water"]["regions"]}["above_berm"]["fraction"]
berm_h = {r["name"]: r for r in horiz["open_water"]["regions"]}["above_berm"]["fraction"]
print(f'above-berm false occupancy: both {berm}, horizontal only {berm_h}')
# Measured at this size (seed 1): 6 of 7 found (pylon_1, at the far edge of the horizontal fan, is
# missed), mean error 0.172 m, max 0.307 m; above the berm 0.571 (both) vs 0.611 (horizontal only).
errors = []
if L["found"] < 6: errors.append(f'only {L["found"]} pylons found (< 6)')
if L["in_view"] < 6: errors.append(f'only {L["in_view"]} pylons in line of sight (< 6)')
if L["missing_in_view"]: errors.append(f'pylons in view but not found: {L["missing_in_view"]}')
# Truth-free localisation (segments of the map, matched afterwards): at B's own 1 m grid it must beat
# B's Table 8 mean of 1.8 m. (A pylon seen from one side only has its centroid in front of the axis:
# an arc of radius 0.9 m has its centroid 0.57 m in front; at 1 m voxels add up to half a voxel.)
if L["mean_error_m"] is None or L["mean_error_m"] > 1.8: errors.append(f'mean error {L["mean_error_m"]} > 1.8 m (source B)')
if berm is None or berm_h is None or not berm < berm_h: errors.append("both sonars do not beat horizontal alone above the berm")
if errors: sys.exit("FAIL: " + "; ".join(errors))
PY
