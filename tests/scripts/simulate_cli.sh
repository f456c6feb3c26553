#!/usr/bin/env bash
# sonarmap simulate: both built-in scenarios write complete datasets; a bad scenario file fails
# with a message naming the line. $1 = sonarmap binary, $2 = source dir, $3 = build dir.
set -euo pipefail
BIN="$1"; BUILD="$3"
OUT="$BUILD/test_simulate_cli"
rm -rf "$OUT"; mkdir -p "$OUT"
fail() { echo "FAIL: $*" >&2; exit 1; }

check_dataset() {  # dir, expected image count, sensors...
  local d="$1" n="$2"; shift 2
  for f in dataset.yaml poses.csv frames.csv ground_truth/scene.yaml ground_truth/objects.csv \
           ground_truth/true_poses.csv ground_truth/scenario.yaml; do
    [ -s "$d/$f" ] || fail "$d/$f missing or empty"
  done
  grep -q '^format: sonarmap-dataset/1' "$d/dataset.yaml" || fail "$d/dataset.yaml: no format line"
  [ "$(head -1 "$d/frames.csv")" = "t,sensor,image" ] || fail "$d/frames.csv header"
  [ "$(head -1 "$d/poses.csv")" = "t,x,y,z,qw,qx,qy,qz" ] || fail "$d/poses.csv header"
  [ "$(head -1 "$d/ground_truth/objects.csv")" = "name,x,y,z" ] || fail "objects.csv header"
  [ "$(($(wc -l < "$d/frames.csv") - 1))" -eq "$n" ] || fail "$d: expected $n frames in frames.csv"
  for s in "$@"; do
    grep -q "id: $s" "$d/dataset.yaml" || fail "$d/dataset.yaml: no sensor $s"
  done
  tail -n +2 "$d/frames.csv" | while IFS=, read -r t sensor image; do
    [ -s "$d/$image" ] || fail "$d/$image missing"
    head -c 8 "$d/$image" | od -An -tx1 | grep -q '89 50 4e 47' || fail "$d/$image is not a PNG"
  done
}

"$BIN" simulate lakebed -o "$OUT/lake" --frames 3 -q > "$OUT/lake.log"
check_dataset "$OUT/lake" 3 oculus
grep -q '^cube,' "$OUT/lake/ground_truth/objects.csv" || fail "lakebed objects.csv has no cube"

"$BIN" simulate bridge -o "$OUT/bridge" --frames 3 --seed 5 -q > "$OUT/bridge.log"
check_dataset "$OUT/bridge" 6 horizontal vertical
[ "$(grep -c '^pylon_' "$OUT/bridge/ground_truth/objects.csv")" -ge 6 ] || fail "bridge: fewer than 6 pylons in objects.csv"
grep -q 'seed: 5' "$OUT/bridge/ground_truth/scenario.yaml" || fail "bridge: --seed not recorded"
# Measured (drifting) poses differ from the true ones at the end of the run.
[ "$(tail -1 "$OUT/bridge/poses.csv")" != "$(tail -1 "$OUT/bridge/ground_truth/true_poses.csv")" ] || fail "bridge: no navigation drift"

"$BIN" simulate harbour -o "$OUT/harbour" --frames 3 -q > "$OUT/harbour.log"
check_dataset "$OUT/harbour" 6 starboard forward_down
[ "$(grep -c '^pile_' "$OUT/harbour/ground_truth/objects.csv")" -eq 6 ] || fail "harbour: not 6 piles in objects.csv"
grep -q '^quay_wall,' "$OUT/harbour/ground_truth/objects.csv" || fail "harbour objects.csv has no quay wall"
# Its ground truth works with evaluate (a coarse map keeps this quick).
printf 'map: {voxel_size_m: 0.5}\n' > "$OUT/coarse.yaml"
"$BIN" map "$OUT/harbour" -o "$OUT/harbour_map" -c "$OUT/coarse.yaml" -q --no-voxels-csv > /dev/null || fail "harbour: map failed"
"$BIN" evaluate "$OUT/harbour_map" --ground-truth "$OUT/harbour" > "$OUT/harbour_eval.txt" || fail "harbour: evaluate failed"
grep -q 'pile_1' "$OUT/harbour_eval.txt" || fail "harbour: evaluate does not report the piles"

# The recorded scenario re-runs to the same images.
"$BIN" simulate "$OUT/bridge/ground_truth/scenario.yaml" -o "$OUT/bridge2" -q > /dev/null
cmp -s "$OUT/bridge/images/horizontal/000001.png" "$OUT/bridge2/images/horizontal/000001.png" || fail "re-run differs"

# --print-scenario gives a scenario that loads.
"$BIN" simulate lakebed --print-scenario > "$OUT/lake_copy.yaml"
"$BIN" simulate "$OUT/lake_copy.yaml" -o "$OUT/lake_copy" --frames 1 -q > /dev/null

# A bad scenario file: non-zero exit, a message naming the file and the line.
sed 's/^  speed_mps: 0.5/  speeed_mps: 0.5/' "$OUT/lake_copy.yaml" > "$OUT/bad.yaml"
line=$(grep -n 'speeed_mps' "$OUT/bad.yaml" | cut -d: -f1)
[ -n "$line" ] || fail "could not make the bad scenario"
if "$BIN" simulate "$OUT/bad.yaml" -o "$OUT/bad" 2> "$OUT/bad.err"; then fail "bad scenario accepted"; fi
grep -q "bad.yaml" "$OUT/bad.err" || fail "error does not name the file: $(cat "$OUT/bad.err")"
grep -q "line $line" "$OUT/bad.err" || fail "error does not name line $line: $(cat "$OUT/bad.err")"
grep -q "speeed_mps" "$OUT/bad.err" || fail "error does not name the key: $(cat "$OUT/bad.err")"
if "$BIN" simulate no_such_thing -o "$OUT/none" 2> "$OUT/none.err"; then fail "unknown scenario accepted"; fi
grep -q "neither a built-in scenario" "$OUT/none.err" || fail "unknown scenario message: $(cat "$OUT/none.err")"

rm -rf "$OUT"
echo "simulate_cli: OK"
