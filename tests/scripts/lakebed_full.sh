#!/usr/bin/env bash
# The lakebed at its own size (89 frames, `sonarmap simulate lakebed` without --frames), mapped with the
# DEFAULTS and with the front end they replaced (configs/pre_issue9_defaults.yaml), both evaluated with
# the honest metrics: the defaults must have the lower phantom rate, the higher surface precision and
# fewer false objects, and keep most of the old recall. It replaces the earlier issue's solid-inclusive
# F1 >= 0.8, a figure that counted every voxel inside a solid as correct (docs/evaluation.md). Issue 9's
# own targets (phantom rate <= 2 %, recall >= 0.85, every object, no false one) are NOT met yet and are
# reported, not asserted (docs/detection.md §7). Skipped (exit 77) in sanitizer builds, where the
# 89-frame maps take ~20 min each; lakebed_quality.sh covers them with 12 frames.
# $1 = sonarmap binary, $2 = source dir, $3 = build dir.
set -euo pipefail
SONARMAP="$1" SRC="$2" BUILD="$3"
if grep -q "^SONARMAP_SANITIZE:BOOL=ON" "$BUILD/CMakeCache.txt" 2>/dev/null; then
  echo "skipped: sanitizer build"
  exit 77
fi
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$SONARMAP" simulate lakebed -o "$WORK/ds" --seed 1 -q >/dev/null || fail "simulate failed"
"$SONARMAP" map "$WORK/ds" -o "$WORK/new" -q --no-voxels-csv >/dev/null || fail "map (defaults) failed"
"$SONARMAP" map "$WORK/ds" -o "$WORK/old" -q --no-voxels-csv -c "$SRC/configs/pre_issue9_defaults.yaml" >/dev/null \
  || fail "map (pre-issue-9 front end) failed"
for m in new old; do
  "$SONARMAP" evaluate "$WORK/$m" --ground-truth "$WORK/ds" --json "$WORK/$m.json" -q >"$WORK/$m.txt" \
    || fail "evaluate $m failed: $(cat "$WORK/$m.txt")"
done
python3 - "$WORK/new.json" "$WORK/old.json" <<'PY'
import json, sys
new, old = (json.load(open(p)) for p in sys.argv[1:3])
for name, j in (("defaults", new), ("pre-issue-9", old)):
    h = j["headline"]
    assert j["frames"] == 89, j["frames"]
    print(f'lakebed 89 frames, {name}: phantom rate {h["phantom_rate"]:.4f} (target <= 0.02), surface precision '
          f'{h["surface_precision"]:.4f}, buried {h["buried_fraction"]:.4f}, recall {h["recall"]:.4f} (target >= 0.85), '
          f'objects missed {h["objects_missed"]} of {h["objects_expected"]}, false {h["false_objects"]} (target 0 and 0)')
n, o = new["headline"], old["headline"]
bad = []
if not n["phantom_rate"] < o["phantom_rate"]: bad.append(f'phantom rate {n["phantom_rate"]} not below {o["phantom_rate"]}')
if not n["surface_precision"] > o["surface_precision"]: bad.append(f'surface precision {n["surface_precision"]} not above {o["surface_precision"]}')
if not n["false_objects"] < o["false_objects"]: bad.append(f'false objects {n["false_objects"]} not fewer than {o["false_objects"]}')
if not n["recall"] > 0.5 * o["recall"]: bad.append(f'recall {n["recall"]} not above half the old front end\'s {o["recall"]}')
if bad:
    sys.exit("FAIL: " + "; ".join(bad))
PY
