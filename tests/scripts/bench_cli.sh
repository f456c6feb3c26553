#!/usr/bin/env bash
# sonarmap bench: the configuration list, a one-frame run of the suite as JSON (every reported field
# present, the map equal to the reference integrator's), the survey mode's CSV, and bad options.
# Timings are not checked (they belong to benchmarks, docs/performance.md).
# $1 = sonarmap binary, $2 = source dir, $3 = build dir.
set -euo pipefail
SONARMAP="$1"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
source "$2/tests/scripts/lib/expect_error.sh"

"$SONARMAP" bench --list >"$WORK/list.txt"
for c in oculus_hf oculus_lf_20cm oculus_lf_10cm seed_b_50cm seed_b_25cm dual; do
  grep -q "^$c " "$WORK/list.txt" || fail "--list lacks $c"
done

"$SONARMAP" bench --case oculus_hf --pooling 4 --repetitions 1 --octomap-repetitions 1 --json >"$WORK/bench.json" 2>/dev/null
python3 - "$WORK/bench.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["statistic"] == "median"
(row,) = r["results"]
assert row["name"] == "oculus_hf" and row["pooling"] == 4 and row["threads"] == 1
for k in ("detection", "tensor", "block_selection", "voxel_update", "total", "cpu"):
    assert row["ms"][k] >= 0, k
assert row["voxel_updates"] > 100000 and row["returns"] > 0
assert row["bytes_per_voxel"] > 8
# the ESDF: 8-byte voxels (static_assert in esdf_map.h) plus per-block slots and hash nodes (~0.1 byte)
assert 8 < row["esdf_bytes_per_voxel"] < 8.5, row["esdf_bytes_per_voxel"]
assert row["octomap"]["rays"] == 16 * row["returns"], (row["octomap"]["rays"], row["returns"])
q = row["quality_vs_reference"]
assert q["max_abs_log_odds_difference"] < 1e-4 and q["class_mismatches"] == 0 and q["observed_mismatches"] == 0, q
PY

"$SONARMAP" bench --survey 12 --case oculus_hf --survey-csv "$WORK/survey.csv" >"$WORK/survey.txt" 2>/dev/null
[ "$(head -1 "$WORK/survey.csv")" = "frame,total_ms,cpu_ms,blocks,voxel_updates,rss_mib,block_mib,control_total_ms,control_cpu_ms" ] || fail "survey csv header"
[ "$(wc -l <"$WORK/survey.csv")" = 13 ] || fail "survey csv rows"
grep -q "median ms" "$WORK/survey.txt" || fail "survey summary"
grep -q "survey/control" "$WORK/survey.txt" || fail "survey load-control column"
grep -q "growth besides blocks" "$WORK/survey.txt" || fail "survey memory line"

expect_error "unknown configuration 'nope'" "$SONARMAP" bench --case nope
expect_error "--repetitions" "$SONARMAP" bench --repetitions 0
expect_error "one --case at most" "$SONARMAP" bench --survey 5 --case oculus_hf,dual
expect_error "control_every must be >= 0" "$SONARMAP" bench --survey 5 --survey-control -1
echo "bench_cli: ok"
