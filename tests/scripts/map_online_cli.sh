#!/usr/bin/env bash
# sonarmap map on the streaming Mapper: --continue gives the map of the whole run, --checkpoint-every
# saves loadable maps, and Ctrl-C (SIGINT) stops the run, saves exactly the frames integrated until
# then and exits 130. The interruption point is made deterministic by replacing one image with a
# named pipe: the run blocks opening it; after SIGINT the test opens and closes the pipe, so the read
# fails, which after a stop request ends the run cleanly.
# $1 = sonarmap binary, $2 = source dir, $3 = build dir.
set -euo pipefail
SONARMAP="$1"
BUILD="$3"
WORK="$(mktemp -d)"
PID=""
trap '[ -n "$PID" ] && kill "$PID" 2>/dev/null; rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

SONARMAP_MAP_TEST_DATASET="$WORK/ds" "$BUILD/tests/sonarmap_tests" --gtest_filter=MapPipeline.SyntheticDataset >/dev/null
[ -f "$WORK/ds/frames.csv" ] || fail "no dataset written"
TOTAL=$(($(wc -l <"$WORK/ds/frames.csv") - 1))
[ "$TOTAL" -gt 40 ] || fail "dataset too small ($TOTAL frames)"

# sub-dataset DIR FIRST COUNT: frames FIRST.. FIRST+COUNT-1 (0-based) of ds, sharing its images.
subset() {
  mkdir -p "$1"
  cp "$WORK/ds/dataset.yaml" "$WORK/ds/poses.csv" "$1/"
  ln -s "$WORK/ds/images" "$1/images"
  { head -1 "$WORK/ds/frames.csv"; tail -n +2 "$WORK/ds/frames.csv" | tail -n +$(($2 + 1)) | head -n "$3"; } >"$1/frames.csv"
}
ply_of() { "$SONARMAP" export "$1" --format ply -o "$2" >/dev/null; }

"$SONARMAP" map "$WORK/ds" -o "$WORK/full" -q >/dev/null

# --continue: the first 25 frames, then the rest on top, equals the whole run.
subset "$WORK/first" 0 25
subset "$WORK/rest" 25 "$TOTAL"
"$SONARMAP" map "$WORK/first" -o "$WORK/a" -q >/dev/null
"$SONARMAP" map "$WORK/rest" -o "$WORK/b" -q --continue "$WORK/a/map.vdb" >/dev/null
cmp -s "$WORK/b/occupied.ply" "$WORK/full/occupied.ply" || fail "--continue: first + rest differs from the whole run"
"$SONARMAP" export "$WORK/b/map.vdb" --format csv -o "$WORK/b.csv" >/dev/null
"$SONARMAP" export "$WORK/full/map.vdb" --format csv -o "$WORK/full.csv" >/dev/null
cmp -s "$WORK/b.csv" "$WORK/full.csv" || fail "--continue: voxels (log-odds, counts) differ from the whole run"
if "$SONARMAP" map "$WORK/rest" -o "$WORK/c" -q --continue "$WORK/nope.vdb" 2>"$WORK/err.txt"; then fail "--continue of a missing file succeeded"; fi

# The memory bound (2 m, below the 5.3 m range: blocks are evicted to a temporary block store every
# frame and reloaded) gives the same map.
printf 'mapper:\n  max_block_distance_from_vehicle_m: 2\n' >"$WORK/bound.yaml"
"$SONARMAP" map "$WORK/ds" -o "$WORK/bound" -q -c "$WORK/bound.yaml" >/dev/null
cmp -s "$WORK/bound/occupied.ply" "$WORK/full/occupied.ply" || fail "memory bound: the map differs from the unbounded run"

# Ctrl-C and checkpoints: frame 30 (0-based) is a named pipe; the run blocks there.
STOP=30
mkdir -p "$WORK/int"
cp "$WORK/ds/dataset.yaml" "$WORK/ds/poses.csv" "$WORK/ds/frames.csv" "$WORK/int/"
cp -r "$WORK/ds/images" "$WORK/int/images"
IMG=$(tail -n +2 "$WORK/ds/frames.csv" | sed -n "$((STOP + 1))p" | cut -d, -f3)
rm "$WORK/int/$IMG"
mkfifo "$WORK/int/$IMG"
"$SONARMAP" map "$WORK/int" -o "$WORK/out" -q --checkpoint-every 10 >"$WORK/int.txt" 2>"$WORK/int_err.txt" &
PID=$!
# The checkpoint after 30 frames: every frame before the pipe is integrated while the run waits on it.
subset "$WORK/first30" 0 "$STOP"
"$SONARMAP" map "$WORK/first30" -o "$WORK/ref30" -q >/dev/null
for _ in $(seq 1 300); do
  if [ -f "$WORK/out/map.vdb" ] && ply_of "$WORK/out/map.vdb" "$WORK/ck.ply" 2>/dev/null &&
     cmp -s "$WORK/ck.ply" "$WORK/ref30/occupied.ply"; then break; fi
  sleep 0.1
done
cmp -s "$WORK/ck.ply" "$WORK/ref30/occupied.ply" || fail "no checkpoint equal to the 30-frame map while the run waited"
ls "$WORK/out" | grep -q tmp && fail "temporary files left by a checkpoint"
kill -INT "$PID"
sleep 0.5
: >"$WORK/int/$IMG"  # the blocked open returns; the read finds no PNG
set +e
wait "$PID"
STATUS=$?
set -e
PID=""
[ "$STATUS" -eq 130 ] || { cat "$WORK/int_err.txt" >&2; fail "SIGINT: exit status $STATUS, expected 130"; }
grep -q "interrupted: $STOP of $TOTAL frames" "$WORK/int.txt" || { cat "$WORK/int.txt" >&2; fail "no interruption summary"; }
python3 - "$WORK/out/run.json" "$STOP" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["interrupted"] is True, r["interrupted"]
assert len(r["frames"]) == int(sys.argv[2]), len(r["frames"])
PY
cmp -s "$WORK/out/occupied.ply" "$WORK/ref30/occupied.ply" || fail "SIGINT: saved map differs from the map of the frames integrated"
ply_of "$WORK/out/map.vdb" "$WORK/final.ply"
cmp -s "$WORK/final.ply" "$WORK/ref30/occupied.ply" || fail "SIGINT: map.vdb differs from the map of the frames integrated"
echo "map online: --continue equals the whole run; checkpoint after 30 frames; SIGINT saved $STOP of $TOTAL frames, exit 130"
