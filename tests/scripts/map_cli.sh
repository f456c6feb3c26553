#!/usr/bin/env bash
# sonarmap map / export / info / config on a synthetic dataset (written by the gtest
# MapPipeline.SyntheticDataset through SONARMAP_MAP_TEST_DATASET), and bad input.
# $1 = sonarmap binary, $2 = source dir, $3 = build dir.
set -euo pipefail
SONARMAP="$1"
BUILD="$3"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
source "$2/tests/scripts/lib/expect_error.sh"

SONARMAP_MAP_TEST_DATASET="$WORK/ds" "$BUILD/tests/sonarmap_tests" --gtest_filter=MapPipeline.SyntheticDataset >/dev/null
[ -f "$WORK/ds/dataset.yaml" ] || fail "no dataset written"

# config --defaults round-trips through --check and is accepted by map.
"$SONARMAP" config --defaults >"$WORK/defaults.yaml"
grep -q "voxel_size_m: 0.1" "$WORK/defaults.yaml" || fail "defaults lack voxel_size_m"
"$SONARMAP" config --check "$WORK/defaults.yaml" | diff - "$WORK/defaults.yaml" || fail "defaults do not reload to themselves"

# map (in a pipe: no progress bar on stderr).
"$SONARMAP" map "$WORK/ds" -o "$WORK/out" -c "$WORK/defaults.yaml" --voxels-csv >"$WORK/map.txt" 2>"$WORK/map_err.txt"
[ ! -s "$WORK/map_err.txt" ] || fail "map wrote to stderr in a pipe: $(cat "$WORK/map_err.txt")"
for f in map.vdb occupied.ply voxels.csv run.json; do [ -s "$WORK/out/$f" ] || fail "missing $f"; done
python3 - "$WORK/out/run.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert len(r["frames"]) == 61, len(r["frames"])
assert r["map"]["occupied_voxels"] > 0
assert r["parameters"]["map"]["voxel_size_m"] == 0.1
assert r["software"]["version"]
print("run.json: %d frames, %.4f s/frame, %d occupied voxels" % (len(r["frames"]), r["timing"]["per_frame_mean_s"], r["map"]["occupied_voxels"]))
PY
ls "$WORK/out" | grep -q tmp && fail "temporary files left in OUT"
head -1 "$WORK/out/voxels.csv" | grep -qx "x,y,z,log_odds,probability" || fail "csv header"

# Without --voxels-csv (the default): same map, no voxels.csv, and the earlier run's voxels.csv is
# removed (no mixed runs). --no-voxels-csv is still accepted and means the same.
cp -r "$WORK/out" "$WORK/out2"
"$SONARMAP" map "$WORK/ds" -o "$WORK/out2" -c "$WORK/defaults.yaml" >/dev/null
[ ! -e "$WORK/out2/voxels.csv" ] || fail "the default run left voxels.csv"
for f in map.vdb occupied.ply run.json; do [ -s "$WORK/out2/$f" ] || fail "default run: missing $f"; done
cmp -s "$WORK/out/occupied.ply" "$WORK/out2/occupied.ply" || fail "leaving out voxels.csv changed the map"
"$SONARMAP" map "$WORK/ds" -o "$WORK/out2" -c "$WORK/defaults.yaml" --no-voxels-csv >/dev/null || fail "--no-voxels-csv refused"
if "$SONARMAP" map "$WORK/ds" -o "$WORK/out2" --voxels-csv --no-voxels-csv >/dev/null 2>&1; then fail "--voxels-csv with --no-voxels-csv accepted"; fi

# info
"$SONARMAP" info "$WORK/out/map.vdb" >"$WORK/info.txt"
grep -q "occupied" "$WORK/info.txt" || fail "info lacks counts"
grep -q "bytes per observed voxel" "$WORK/info.txt" || fail "info lacks bytes per voxel"
grep -q "(sonarmap-map/2, checksums ok)" "$WORK/info.txt" || fail "info: a new map is not version 2"
# An old file shows its own version, not the build's.
"$SONARMAP" info "$2/tests/data/maps/v1_fixture.vdb" | grep -q "(sonarmap-map/1, checksums ok)" || fail "info: the version-1 fixture is not shown as version 1"

# export in each format
"$SONARMAP" export "$WORK/out/map.vdb" --format csv -o "$WORK/e.csv"
cmp -s "$WORK/e.csv" "$WORK/out/voxels.csv" || fail "export csv differs from map's voxels.csv"
"$SONARMAP" export "$WORK/out/map.vdb" --format ply -o "$WORK/e.ply"
cmp -s "$WORK/e.ply" "$WORK/out/occupied.ply" || fail "export ply differs from map's occupied.ply"
"$SONARMAP" export "$WORK/out/map.vdb" --format octomap -o "$WORK/e.bt"
"$SONARMAP" export "$WORK/out/map.vdb" --format octomap -o "$WORK/e.ot"
"$SONARMAP" export "$WORK/out/map.vdb" --format vdb -o "$WORK/e.vdb"
for f in e.bt e.ot e.vdb; do [ -s "$WORK/$f" ] || fail "missing $f"; done
head -1 "$WORK/e.bt" | grep -qa "# Octomap OcTree binary file" || fail ".bt header"
head -1 "$WORK/e.ot" | grep -qa "# Octomap OcTree file" || fail ".ot header"
"$SONARMAP" info "$WORK/e.vdb" >/dev/null || fail "exported vdb is not a loadable map"
expect_error ".bt" "$SONARMAP" export "$WORK/out/map.vdb" --format octomap -o "$WORK/e.octree"

# bad input: missing dataset
expect_error "$WORK/nope" "$SONARMAP" map "$WORK/nope" -o "$WORK/bad1"
[ ! -e "$WORK/bad1" ] || fail "output dir created for a missing dataset"

# unknown config key: names the file and line
printf 'map:\n  voxel_size_m: 0.2\n  voxel_sise: 3\n' >"$WORK/typo.yaml"
expect_error "typo.yaml: map.voxel_sise (line 3): unknown key" "$SONARMAP" map "$WORK/ds" -o "$WORK/bad2" -c "$WORK/typo.yaml"
[ ! -e "$WORK/bad2" ] || fail "output dir created for a bad config"

# a frame outside the pose record: names frames.csv and its line; OUT keeps its old files only
cp -r "$WORK/ds" "$WORK/ds_bad"
python3 - "$WORK/ds_bad/frames.csv" <<'PY'
import sys
p = sys.argv[1]
lines = open(p).read().splitlines()[:11]  # line 11 is the last frame: times stay increasing
cells = lines[10].split(",")
cells[0] = "999.5"
lines[10] = ",".join(cells)
open(p, "w").write("\n".join(lines) + "\n")
PY
mkdir -p "$WORK/bad3"
echo keep >"$WORK/bad3/old.txt"
expect_error "frames.csv: line 11" "$SONARMAP" map "$WORK/ds_bad" -o "$WORK/bad3"
[ "$(ls "$WORK/bad3")" = "old.txt" ] || fail "partial files in OUT after a failed run: $(ls "$WORK/bad3")"

# a wrong image size names the image
python3 - "$WORK/ds_bad/frames.csv" <<'PY'
import sys
p = sys.argv[1]
lines = open(p).read().splitlines()
cells = lines[10].split(",")
cells[0] = "9.5"
lines[10] = ",".join(cells)
open(p, "w").write("\n".join(lines) + "\n")
PY
python3 -c "
import struct,zlib,sys
def png(w,h):
    raw=b''.join(b'\x00'+bytes(w) for _ in range(h))
    c=lambda t,d: struct.pack('>I',len(d))+t+d+struct.pack('>I',zlib.crc32(t+d)&0xffffffff)
    return b'\x89PNG\r\n\x1a\n'+c(b'IHDR',struct.pack('>IIBBBBB',w,h,8,0,0,0,0))+c(b'IDAT',zlib.compress(raw))+c(b'IEND',b'')
open(sys.argv[1],'wb').write(png(10,10))
" "$WORK/ds_bad/images/down_005.png"
expect_error "down_005.png" "$SONARMAP" map "$WORK/ds_bad" -o "$WORK/bad4"
[ ! -e "$WORK/bad4" ] || fail "output dir created for a bad image"

# a corrupt map file
cp "$WORK/out/map.vdb" "$WORK/corrupt.vdb"
printf '\x00\x00\x00\x00' | dd of="$WORK/corrupt.vdb" bs=1 seek=400 conv=notrunc status=none
expect_error "$WORK/corrupt.vdb" "$SONARMAP" info "$WORK/corrupt.vdb"
echo "map_cli: all checks passed"
