#!/usr/bin/env bash
# Map-quality regression on a reduced lakebed (source A's scene): simulate 12 of the 89 frames, map with
# the DEFAULT parameters, evaluate against the ground truth, and require F1 / precision / recall above
# floors measured at this size (docs/experiments.md, "CI checks") minus a margin. A change to the
# model, the integrator, the preprocessing, the map or the metrics that costs map quality fails here.
# $1 = sonarmap binary, $2 = source dir, $3 = build dir. Small enough for CI under ASan.
set -euo pipefail
SONARMAP="$1"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$SONARMAP" simulate lakebed -o "$WORK/ds" --frames 12 --seed 1 -q >/dev/null || fail "simulate failed"
"$SONARMAP" map "$WORK/ds" -o "$WORK/out" -q >/dev/null || fail "map failed"
"$SONARMAP" evaluate "$WORK/out" --ground-truth "$WORK/ds" --json "$WORK/metrics.json" >"$WORK/report.txt" \
  || fail "evaluate failed: $(cat "$WORK/report.txt")"

# Floors: measured at 12 frames, seed 1 (precision 0.611, recall 0.628, F1 0.619, surface precision 0.158;
# docs/experiments.md) minus ~0.05 (surface precision: minus 0.02; the old floor-0 defaults give 0.094,
# source A's model without the first-return free space 0.143).
python3 - "$WORK/metrics.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
c, h, si = j["classes"], j["headline"], j["solid_inclusive"]
print(f'lakebed 12 frames: phantom rate {h["phantom_rate"]:.4f} surface precision {h["surface_precision"]:.4f} '
      f'buried {h["buried_fraction"]:.4f} recall {h["recall"]:.4f}; objects expected {h["objects_expected"]}, '
      f'missed {h["objects_missed"]}, false {h["false_objects"]}; solid-inclusive precision '
      f'{si["precision_solids_correct"]:.4f} F1 {si["f1_solids_correct"]:.4f} (occupied {c["occupied"]})')
assert j["frames"] == 12, j["frames"]
assert c["surface"] + c["near"] + c["phantom"] + c["buried"] == c["occupied"], c
# Floors kept from before issue 9 (solid-inclusive figures, recall now over the surface in line of
# sight). The issue-9 targets (phantom rate <= 2 %, recall >= 0.85, every object and no false one)
# are for the scenario's defaults at its own size, not this 12-frame map.
floors = {"f1_solids_correct": (si, 0.57), "precision_solids_correct": (si, 0.56), "recall": (h, 0.58)}
bad = [f"{k} = {d[k]} < {v}" for k, (d, v) in floors.items() if d[k] is None or d[k] < v]
# Most occupied voxels outside solids lie within 1 m of a surface.
if not h["phantom_rate"] < 0.5: bad.append(f'phantom rate {h["phantom_rate"]} >= 0.5')
if bad:
    sys.exit("FAIL: " + "; ".join(bad))
PY
