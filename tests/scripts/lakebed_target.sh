#!/usr/bin/env bash
# The issue's map-quality target on source A's scene: the built-in lakebed scenario at its own size
# (89 frames, `sonarmap simulate lakebed` without --frames), mapped with the DEFAULT parameters, must
# reach F1 >= 0.8 (measured 0.805, precision 0.739, recall 0.884; docs/experiments.md). Skipped
# (exit 77) in sanitizer builds, where the 89-frame map takes ~20 min; lakebed_quality.sh covers
# them with 12 frames.
# $1 = sonarmap binary, $2 = source dir, $3 = build dir.
set -euo pipefail
SONARMAP="$1" BUILD="$3"
if grep -q "^SONARMAP_SANITIZE:BOOL=ON" "$BUILD/CMakeCache.txt" 2>/dev/null; then
  echo "skipped: sanitizer build"
  exit 77
fi
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$SONARMAP" simulate lakebed -o "$WORK/ds" --seed 1 -q >/dev/null || fail "simulate failed"
"$SONARMAP" map "$WORK/ds" -o "$WORK/out" -q --no-voxels-csv >/dev/null || fail "map failed"
"$SONARMAP" evaluate "$WORK/out" --ground-truth "$WORK/ds" --json "$WORK/metrics.json" >"$WORK/report.txt" \
  || fail "evaluate failed: $(cat "$WORK/report.txt")"
python3 - "$WORK/metrics.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
si, h = j["solid_inclusive"], j["headline"]
print(f'lakebed {j["frames"]} frames, defaults: solid-inclusive precision {si["precision_solids_correct"]:.4f} '
      f'recall {h["recall"]:.4f} F1 {si["f1_solids_correct"]:.4f}; phantom rate {h["phantom_rate"]:.4f}, '
      f'surface precision {h["surface_precision"]:.4f}, buried {h["buried_fraction"]:.4f}, '
      f'objects missed {h["objects_missed"]} of {h["objects_expected"]}, false {h["false_objects"]}')
assert j["frames"] == 89, j["frames"]
# The target of the issue before issue 9, on its (solid-inclusive) F1.
if not si["f1_solids_correct"] >= 0.8:
    sys.exit(f'FAIL: F1 (solids counted correct) {si["f1_solids_correct"]:.4f} < 0.8 (the earlier issue\'s target)')
PY
