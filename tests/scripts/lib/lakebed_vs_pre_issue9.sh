# Sourced by lakebed_quality.sh and lakebed_full.sh (not a test itself: tests/scripts/lib/ is not globbed).
# lakebed_vs_pre_issue9 SONARMAP SRC WORK FRAMES: simulates the lakebed (FRAMES frames; 0 = the
# scenario's own), maps it with the DEFAULTS, with configs/pre_issue9_defaults.yaml and with the
# defaults but elevation attribution off (the defaults before docs/detection.md §8), evaluates all
# three with the honest metrics, and fails unless the defaults have the lower phantom rate, the higher
# surface precision, fewer false objects and more than half the old recall than the pre-issue-9 front
# end (§7), and a phantom rate clearly below attribution off's at no more than 0.05 less recall (§8).
lakebed_vs_pre_issue9() {
  local sonarmap="$1" src="$2" work="$3" frames="$4"
  local frame_args=()
  [ "$frames" -gt 0 ] && frame_args=(--frames "$frames")
  "$sonarmap" simulate lakebed -o "$work/ds" "${frame_args[@]}" --seed 1 -q >/dev/null || fail "simulate failed"
  "$sonarmap" map "$work/ds" -o "$work/new" -q --no-voxels-csv >/dev/null || fail "map (defaults) failed"
  "$sonarmap" map "$work/ds" -o "$work/old" -q --no-voxels-csv -c "$src/configs/pre_issue9_defaults.yaml" >/dev/null \
    || fail "map (pre-issue-9 front end) failed"
  printf 'integrator: {elevation_attribution: false}\n' >"$work/noattr.yaml"
  "$sonarmap" map "$work/ds" -o "$work/noattr" -q --no-voxels-csv -c "$work/noattr.yaml" >/dev/null \
    || fail "map (attribution off) failed"
  local m
  for m in new old noattr; do
    "$sonarmap" evaluate "$work/$m" --ground-truth "$work/ds" --json "$work/$m.json" -q >"$work/$m.txt" \
      || fail "evaluate $m failed: $(cat "$work/$m.txt")"
  done
  python3 - "$work/new.json" "$work/old.json" "$work/noattr.json" "$frames" <<'PY'
import json, sys
new, old, noattr = (json.load(open(p)) for p in sys.argv[1:4])
frames = int(sys.argv[4]) or 89  # the scenario's own size
for name, j in (("defaults", new), ("pre-issue-9", old), ("attribution off", noattr)):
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
# Elevation attribution (γ 4, w_max 4, on by default since docs/detection.md §8) against the same
# defaults without it. Measured: 12 frames, seeds 1-3: phantom rate lower by 0.0062-0.0066 (spread
# 0.0004), recall +0.0015 to +0.006; 89 frames, seed 1: 0.058 -> 0.038, recall 0.791 -> 0.765. Required:
# lower by at least half the smallest measured gain (0.003 at 12 frames, 0.010 at 89), recall at
# most 0.05 lower.
a = noattr["headline"]
margin = 0.010 if frames >= 89 else 0.003
if not n["phantom_rate"] <= a["phantom_rate"] - margin:
    bad.append(f'phantom rate {n["phantom_rate"]} not {margin} below attribution off\'s {a["phantom_rate"]}')
if not n["recall"] >= a["recall"] - 0.05: bad.append(f'recall {n["recall"]} more than 0.05 below attribution off\'s {a["recall"]}')
if bad:
    sys.exit("FAIL: " + "; ".join(bad))
PY
}
