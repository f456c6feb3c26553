#!/usr/bin/env bash
# Regenerates the seed corpora in fuzz/corpus/<target>/ (committed; small on purpose, so that
# mutations stay fast). usage: bash fuzz/make_corpus.sh SONARMAP_BINARY
# Seeds: a shrunk copy of the real Oculus ping (tests/data/oculus_m1200d, BSD-3, University of
# Washington), synthetic ARIS files and DIDSON JSON, the PNG fixtures of tests/data/png, a tiny
# dataset, the default config, and a map file and a learned model written by sonarmap itself.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN="$(realpath "$1")"
C=fuzz/corpus
rm -rf "$C"
mkdir -p "$C"/{oculus,aris,didson,png,dataset,config,map_file,learned_model}
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT

python3 - tests/data/oculus_m1200d/one_ping_8bit.raw "$C" <<'PY'
import struct, sys
ping = bytearray(open(sys.argv[1], "rb").read())
rows, beams, off = 4, 256, 2048
small = ping[:off] + ping[off:off + rows * beams]
struct.pack_into("<I", small, 10, len(small) - 16)      # payloadSize
struct.pack_into("<H", small, 106, rows)                 # nRanges
struct.pack_into("<I", small, 114, rows * beams)         # imageSize
struct.pack_into("<I", small, 118, len(small))           # messageSize
open(sys.argv[2] + "/oculus/small_v1.raw", "wb").write(small)
open(sys.argv[2] + "/oculus/small_v1_x2.raw", "wb").write(small + small)
def aris(beams_mode, beams, samples, frames):
    out = bytearray(1024)
    struct.pack_into("<IIIIII", out, 0, 0x05464444, frames, 0, 0, beams, 0)
    struct.pack_into("<I", out, 24, samples)
    for i in range(frames):
        h = bytearray(1024)
        struct.pack_into("<IQI", h, 0, i, 1600000000000000 + i * 66667, 0x05464444)
        struct.pack_into("<I", h, 436, beams_mode)
        struct.pack_into("<I", h, 452, 20)
        struct.pack_into("<f", h, 464, 1480.0)
        struct.pack_into("<I", h, 468, samples)
        struct.pack_into("<I", h, 476, 2000)
        struct.pack_into("<I", h, 516, 1)
        out += h + bytes((k * 7 + i) % 256 for k in range(beams * samples))
    return out
open(sys.argv[2] + "/aris/two_frames_48.aris", "wb").write(aris(1, 48, 16, 2))
open(sys.argv[2] + "/aris/one_frame_128.aris", "wb").write(aris(9, 128, 8, 1))
PY

cat > "$C/didson/sensor_with_table.json" <<'JSON'
{"fov": 0.5026548245743669, "min_range": 2.25, "max_range": 11.25, "num_beams": 4, "num_bins": 512,
 "azimuths": [-0.25, -0.08, 0.08, 0.25], "noise": 0.0, "rx_gain": 20, "psf": [0.1, 0.8, 0.1], "taper": [1, 1, 1, 1]}
JSON
cat > "$C/didson/frame_uniform.json" <<'JSON'
{"fov": 0.5026548245743669, "min_range": 2.25, "max_range": 11.25, "num_beams": 96, "num_bins": 512, "rx_gain": 20}
JSON

for k in grey8 grey16 grey8_interlaced rgb_grey palette_grey; do cp "tests/data/png/$k.png" "$C/png/"; done

# A dataset: dataset.yaml, poses.csv, frames.csv joined by lines "--" (fuzz/fuzz_common.h).
cat > "$C/dataset/quaternions.txt" <<'EOF2'
format: sonarmap-dataset/1
world_frame: ENU
sensors:
  - id: s
    beams: 4
    range_bins: 8
    range_min_m: 0.5
    range_max_m: 5.0
    fov_deg: 60
    elevation_aperture_deg: 12
    intensity_bits: 8
    mounting: {xyz_m: [0.1, 0, -0.2], rpy_deg: [0, 20, 0]}
--
t,x,y,z,qw,qx,qy,qz
0,0,0,1,1,0,0,0
1,0.1,0,1,0.7071067811865476,0,0,0.7071067811865476
--
t,sensor,image
0.5,s,images/0.png
EOF2
cat > "$C/dataset/geodetic_rpy_two_sensors.txt" <<'EOF2'
format: sonarmap-dataset/1
world_frame: NED
origin: {lat_deg: 47.6, lon_deg: -122.3, alt_m: 0}
sensors:
  - {id: h, beams: 3, range_bins: 5, range_max_m: 10, bearings_deg: [-10, 0, 10], elevation_aperture_deg: 20, intensity_bits: 16}
  - {id: v, beams: 2, range_bins: 5, range_min_m: 1, range_max_m: 10, fov_deg: 20, elevation_aperture_deg: 12}
--
t,lat,lon,depth,roll,pitch,yaw
0,47.6,-122.3,5,0,0,0
2,47.60001,-122.3,5.5,0.01,-0.02,1.5
--
t,sensor,image
1,h,h/1.png
1,v,v/1.png
EOF2

"$BIN" config --defaults > "$C/config/defaults.yaml"
cat > "$C/config/overrides.yaml" <<'EOF2'
map: {voxel_size_m: 0.2, block_size: 8}
model: {elevation_levels: 5, lambda: 0.4}
navigation: {clock_offset_s: 0.5}
fusion: {mode: per_sensor_layers}
sensors:
  v:
    model: {sigma_elevation_deg: 2}
EOF2

# A tiny map and a tiny learned model, written by sonarmap.
mkdir -p "$WORK/ds/images" "$WORK/noise" "$WORK/objects"
sed -n '1,/^--$/p' "$C/dataset/quaternions.txt" | sed '$d' > "$WORK/ds/dataset.yaml"
printf 't,x,y,z,qw,qx,qy,qz\n0,0,0,1,1,0,0,0\n1,0.1,0,1,1,0,0,0\n' > "$WORK/ds/poses.csv"
printf 't,sensor,image\n0.5,s,images/0.png\n' > "$WORK/ds/frames.csv"
python3 tests/data/png/make_pngs.py grey8 "$WORK/ds/images/0.png" 8 4
printf 'map: {voxel_size_m: 0.5, block_size: 4}\npreprocess: {downsample: 1}\n' > "$WORK/coarse.yaml"
"$BIN" map "$WORK/ds" -o "$WORK/m" -c "$WORK/coarse.yaml" -q --no-voxels-csv >/dev/null
cp "$WORK/m/map.vdb" "$C/map_file/small.vdb"
for i in 0 1; do
  python3 tests/data/png/make_pngs.py grey8 "$WORK/noise/$i.png" 8 4
  python3 tests/data/png/make_pngs.py grey8 "$WORK/objects/$i.png" 8 4
done
"$BIN" calibrate --noise "$WORK/noise" --objects "$WORK/objects" -o "$C/learned_model/small.json" --cell 4,2 --bins 8bit:4 >/dev/null
du -sh "$C"/*
