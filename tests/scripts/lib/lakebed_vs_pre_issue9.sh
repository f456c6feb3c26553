# Sourced by lakebed_quality.sh and lakebed_full.sh (not a test itself: tests/scripts/lib/ is not globbed).
# lakebed_vs_pre_issue9 SONARMAP SRC WORK FRAMES: simulates the lakebed (FRAMES frames; 0 = the
# scenario's own), maps it with the DEFAULTS and with configs/pre_issue9_defaults.yaml, evaluates both
# with the honest metrics, and fails unless the defaults have the lower phantom rate, the higher
# surface precision, fewer false objects and more than half the old recall (docs/detection.md §7).
lakebed_vs_pre_issue9() {
  local sonarmap="$1" src="$2" work="$3" frames="$4"
  local frame_args=()
  [ "$frames" -gt 0 ] && frame_args=(--frames "$frames")
  "$sonarmap" simulate lakebed -o "$work/ds" "${frame_args[@]}" --seed 1 -q >/dev/null || fail "simulate failed"
  "$sonarmap" map "$work/ds" -o "$work/new" -q --no-voxels-csv >/dev/null || fail "map (defaults) failed"
  "$sonarmap" map "$work/ds" -o "$work/old" -q --no-voxels-csv -c "$src/configs/pre_issue9_defaults.yaml" >/dev/null \
    || fail "map (pre-issue-9 front end) failed"
  local m
  for m in new old; do
    "$sonarmap" evaluate "$work/$m" --ground-truth "$work/ds" --json "$work/$m.json" -q >"$work/$m.txt" \
      || fail "evaluate $m failed: $(cat "$work/$m.txt")"
  done
  python3 - "$work/new.json" "$work/old.json" "$frames" <<'PY'
import json, sys
new, old = (json.load(open(p)) for p in sys.argv[1:3])
frames = int(sys.argv[3]) or 89  # the scenario's own size
for name, j in (("defaults", new), ("pre-issue-9", old)):
    c, h = j["classes"], j["headline"]
    assert j["frames"] == frames, j["frames"]
    assert c["surface"] + c["near"] + c["phantom"] + c["buried"] == c["occupied"], c
    print(f'lakebed {frames} frames, {name}: phantom rate {h["phantom_rate"]:.4f} (target <= 0.02), surface precision '
          f'{h["surface_precision"]:.4f}, buried {h["buried_fraction"]:.4f}, recall {h["recall"]:.4f} (target >= 0.85), '
          f'objects missed {h["objects_missed"]} of {h["objects_expected"]}, false {h["false_objects"]} (target 0 and 0; '
          f'occupied {c["occupied"]})')
n, o = new["headline"], old["headline"]
bad = []
if not n["phantom_rate"] < o["phantom_rate"]: bad.append(f'phantom rate {n["phantom_rate"]} not below {o["phantom_rate"]}')
if not n["surface_precision"] > o["surface_precision"]: bad.append(f'surface precision {n["surface_precision"]} not above {o["surface_precision"]}')
if not n["false_objects"] < o["false_objects"]: bad.append(f'false objects {n["false_objects"]} not fewer than {o["false_objects"]}')
# Guard: the defaults must still see most of what the old front end saw (measured 0.44 vs 0.63 at 12
# frames, 0.80 vs 0.88 at 89); a detector that loses the bed fails here.
if not n["recall"] > 0.5 * o["recall"]: bad.append(f'recall {n["recall"]} not above half the old front end\'s {o["recall"]}')
if bad:
    sys.exit("FAIL: " + "; ".join(bad))
PY
}
