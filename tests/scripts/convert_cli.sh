#!/usr/bin/env bash
# `sonarmap convert` and `sonarmap stats` on the real data. $1 = sonarmap binary, $2 = source dir, $3 = build dir.
set -euo pipefail
bin="$1"; src="$2"; build="$3"
data="$src/tests/data"
[ -f "$data/oculus_m1200d/three_pings_8bit.raw" ] && [ -d "$data/didson_hull/test" ] || { echo "FAIL: test data missing under $data"; exit 1; }
out="$(mktemp -d "$build/convert_cli.XXXXXX")"
trap 'rm -rf "$out"' EXIT

"$bin" convert "$data/oculus_m1200d/three_pings_8bit.raw" -o "$out/oculus" | tee "$out/log.txt"
grep -q "static identity pose" "$out/log.txt"
test -f "$out/oculus/dataset.yaml" && test -f "$out/oculus/poses.csv" && test -f "$out/oculus/images/000002.png"
test "$(wc -l < "$out/oculus/frames.csv")" -eq 4
test "$(wc -l < "$out/oculus/poses.csv")" -eq 3
grep -q "format: sonarmap-dataset/1" "$out/oculus/dataset.yaml"

"$bin" convert "$data/didson_hull/test" -o "$out/didson" --sensor-id didson_hull
test "$(wc -l < "$out/didson/frames.csv")" -eq 6
grep -q "id: didson_hull" "$out/didson/dataset.yaml"

# A second run into the same folder must refuse without --overwrite.
if "$bin" convert "$data/didson_hull/test" -o "$out/didson" 2>"$out/err.txt"; then exit 1; fi
grep -q "overwrite" "$out/err.txt"

# Unknown input: a clear error.
echo "not sonar" > "$out/junk.bin"
if "$bin" convert "$out/junk.bin" -o "$out/junk" 2>"$out/err.txt"; then exit 1; fi
grep -q "unknown sonar format" "$out/err.txt"

"$bin" stats "$out/oculus/images/000000.png" --thresholds 10,50 --bins 32 --json "$out/stats.json" --plot "$out/stats.png"
test -s "$out/stats.png"
python3 - "$out/stats.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
assert j["pixels"] == 703 * 256, j["pixels"]
assert [f["threshold"] for f in j["flooring"]] == [10, 50]
assert 0 < j["flooring"][0]["fraction_zero_after"] < j["flooring"][1]["fraction_zero_after"] < 1
assert sum(j["histogram"]["counts"]) == j["pixels"]
PY
echo "convert_cli: ok"
