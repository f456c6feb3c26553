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
c = j["classification"]
floors = {"f1": 0.57, "precision": 0.56, "recall": 0.58}
# Precision without the voxels inside solids (below the floor): the metric's precision counts them as
# correct, so a map that marks the whole (mostly underground) fan occupied scores HIGH F1 (the old
# defaults, floor threshold 0: F1 0.875 at this size). This floor catches that regression.
interior = c["interior_true_positive"]
c["surface_precision"] = (c["true_positive"] - interior) / max(1, c["occupied"] - interior)
floors["surface_precision"] = 0.14
bad = [f"{k} = {c[k]:.4f} < {v}" for k, v in floors.items() if c[k] is None or c[k] < v]
print(f'lakebed 12 frames: precision {c["precision"]:.4f} recall {c["recall"]:.4f} F1 {c["f1"]:.4f} '
      f'surface precision {c["surface_precision"]:.4f} '
      f'(occupied {c["occupied"]}, surface voxels {c["surface_voxels"]})')
if bad:
    sys.exit("FAIL: " + "; ".join(bad))
assert j["frames"] == 12, j["frames"]
PY
