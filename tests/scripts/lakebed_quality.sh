#!/usr/bin/env bash
# Map-quality regression on a reduced lakebed (source A's scene): simulate 12 of the 89 frames, map it
# with the DEFAULTS and with the front end they replaced (configs/pre_issue9_defaults.yaml: raw floor,
# detection before percentile pooling, log-odds sum, silent beams free to the maximum range), evaluate
# both against the ground truth with the honest metrics (docs/evaluation.md), and require the defaults
# to be the better map where issue 9 says they must be: fewer phantoms, a larger share of occupied
# voxels on the surface, fewer false objects. Recall is what the defaults pay for it (docs/detection.md
# §7); it has a guard, not a target.
# $1 = sonarmap binary, $2 = source dir, $3 = build dir. Small enough for CI under ASan.
set -euo pipefail
SONARMAP="$1"
SRC="$2"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$SONARMAP" simulate lakebed -o "$WORK/ds" --frames 12 --seed 1 -q >/dev/null || fail "simulate failed"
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
    c, h = j["classes"], j["headline"]
    print(f'lakebed 12 frames, {name}: phantom rate {h["phantom_rate"]:.4f} surface precision {h["surface_precision"]:.4f} '
          f'buried {h["buried_fraction"]:.4f} recall {h["recall"]:.4f}; objects expected {h["objects_expected"]}, '
          f'missed {h["objects_missed"]}, false {h["false_objects"]} (occupied {c["occupied"]})')
    assert j["frames"] == 12, j["frames"]
    assert c["surface"] + c["near"] + c["phantom"] + c["buried"] == c["occupied"], c
n, o = new["headline"], old["headline"]
bad = []
if not n["phantom_rate"] < o["phantom_rate"]: bad.append(f'phantom rate {n["phantom_rate"]} not below the old front end\'s {o["phantom_rate"]}')
if not n["surface_precision"] > o["surface_precision"]: bad.append(f'surface precision {n["surface_precision"]} not above {o["surface_precision"]}')
if not n["false_objects"] < o["false_objects"]: bad.append(f'false objects {n["false_objects"]} not fewer than {o["false_objects"]}')
# Guard: the defaults must still see most of what the old front end saw (measured: 0.44 vs 0.63 at
# this size, 0.80 at the scenario's 89 frames); a detector that loses the bed fails here.
if not n["recall"] > 0.5 * o["recall"]: bad.append(f'recall {n["recall"]} not above half the old front end\'s {o["recall"]}')
if bad:
    sys.exit("FAIL: " + "; ".join(bad))
PY
