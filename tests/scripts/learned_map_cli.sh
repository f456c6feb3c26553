#!/usr/bin/env bash
# Source B end to end in `sonarmap map` (model.kind learned, docs/learned_models.md): a small simulated
# scene; a model calibrated by `sonarmap calibrate` on simulated background frames (the same sonar in
# empty water) and on frames of the scene from another seed; the test frames mapped with it in both
# fusion modes and evaluated against the scene's truth. The Mapper-vs-batch equality is in
# tests/learned_chain_test.cpp.
# $1 = sonarmap binary, $2 = source dir, $3 = build dir.
set -euo pipefail
BIN="$1"; BUILD="$3"
WORK="$(mktemp -d "$BUILD/learned_map_cli.XXXXXX")"
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
cd "$WORK"

# A 1 m cube on a flat floor, a 64-beam × 120-bin 8-bit sonar tilted 25° down, one 6 m lane, 12 frames.
cat > scene.yaml <<'YAML'
name: small_lakebed
seed: 1
frames: 12
scene:
  world_frame: ENU
  floor: {type: plane, z_m: 0.0, reflectivity: 0.25}
  objects:
    - {name: cube, type: box, centre_m: [8, 0, 0.5], size_m: [1, 1, 1], rpy_deg: [0, 0, 25], reflectivity: 1.0}
sensors:
  - id: fls
    beams: 64
    range_bins: 120
    range_min_m: 0.3
    range_max_m: 12.0
    fov_deg: 90
    elevation_aperture_deg: 20
    intensity_bits: 8
    mounting: {xyz_m: [0.4, 0.0, -0.1], rpy_deg: [0.0, 25.0, 0.0]}
trajectory: {type: lawn_mower, start_m: [0, -1, 2.5], heading_deg: 0, lane_length_m: 6, lane_spacing_m: 2, lanes: 1, speed_mps: 0.5, frame_rate_hz: 1}
navigation_drift: {fraction_of_distance: 0.0}
YAML
# Background: the same sonar and track in empty water (no floor, no object), another seed.
sed -e '/^  floor:/d' -e '/^  objects:/,/^    - {name: cube/d' -e 's/^seed: 1/seed: 2/' scene.yaml > background.yaml
sed -e 's/^seed: 1/seed: 3/' scene.yaml > training.yaml
grep -q "cube" background.yaml && fail "the background scene still has the cube"
"$BIN" simulate background.yaml -o bg -q >/dev/null
"$BIN" simulate training.yaml -o train -q >/dev/null
"$BIN" simulate scene.yaml -o test -q >/dev/null
mkdir -p models
"$BIN" calibrate --noise bg/images/fls --objects train/images/fls -o models/b.json --cell 4,4 >/dev/null

# The model path is relative to the config file's directory, not to the working directory.
mkdir -p conf
printf 'map: {voxel_size_m: 0.2}\nmodel:\n  kind: learned\n  learned_model_file: ../models/b.json\n' > conf/learned.yaml
printf 'map: {voxel_size_m: 0.2}\nmodel:\n  kind: learned\n  learned_model_file: ../models/b.json\nfusion: {mode: per_sensor_layers}\n' > conf/layers.yaml
"$BIN" config --check conf/learned.yaml >/dev/null || fail "config --check refuses the learned config"
"$BIN" map test -o mB -c conf/learned.yaml -q >/dev/null
"$BIN" map test -o mL -c conf/layers.yaml -q >/dev/null
python3 -c 'import json, sys; m = json.load(open(sys.argv[1]))["parameters"]["model"]; sys.exit(m["kind"] != "learned" or m["learned_model_file"] != "../models/b.json")' mB/run.json \
  || fail "run.json does not record model.kind learned and its file"

"$BIN" evaluate mB --ground-truth test -q --json eB.json >/dev/null
"$BIN" evaluate mL --ground-truth test -q --json eL.json >/dev/null
python3 - eB.json eL.json <<'PY'
import json, sys
b, l = (json.load(open(p)) for p in sys.argv[1:3])
def find(d, key):
    if isinstance(d, dict):
        if key in d: return d[key]
        for v in d.values():
            r = find(v, key)
            if r is not None: return r
    return None
for name, e in (("shared_map", b), ("per_sensor_layers", l)):
    occupied, phantom = find(e, "occupied"), find(e, "phantom_rate")
    recall = find(e, "recall")
    recall = recall["recall"] if isinstance(recall, dict) else recall
    print(f"{name}: occupied {occupied}, phantom rate {phantom}, recall {recall}")
    # Qualitative, not tuned: B's chain must put evidence on the scene (measured: phantom 14 %, recall 0.18);
    # a chain that mapped noise would have most occupied voxels in open water.
    assert occupied and occupied > 100, "almost nothing occupied"
    assert phantom < 0.5, f"phantom rate {phantom}: most occupied voxels are in open water"
    assert recall > 0.05, f"recall {recall}: the scene's surfaces were not mapped"
# One sensor: per-sensor layers fuse one layer, the same map as the shared map.
assert find(b, "occupied") == find(l, "occupied"), "one sensor: the layers' pool differs from the shared map"
PY

# `sonarmap detect` with model.kind learned writes B's returns (the pixels whose Bayesian image
# exceeds ½), not the tensor chain's noise-floor mask: checked pixel by pixel against bayes-image's
# detection and noise probabilities (another command, the model file read on its own), and against
# the default detector's mask, which must differ.
IMG="test/images/fls/$(ls test/images/fls | head -1)"
"$BIN" detect "$IMG" --sonar test/dataset.yaml -c conf/learned.yaml -o mask_learned.png > detect_learned.txt \
  || fail "detect with model.kind learned failed"
grep -q "learned model ../models/b.json" detect_learned.txt || fail "detect does not say it used the learned model: $(cat detect_learned.txt)"
"$BIN" detect "$IMG" --sonar test/dataset.yaml -o mask_tensor.png >/dev/null || fail "detect (defaults) failed"
"$BIN" bayes-image models/b.json "$IMG" -o bayes.png --detection det.npy --noise noise.npy > bayes.txt
python3 - mask_learned.png mask_tensor.png det.npy noise.npy detect_learned.txt bayes.txt <<'PY'
import re, struct, sys, zlib
def png_grey8(path):
    d = open(path, "rb").read()
    pos, idat, w = 8, b"", 0
    while pos < len(d):
        n, tag = struct.unpack(">I4s", d[pos:pos + 8])
        body = d[pos + 8:pos + 8 + n]
        if tag == b"IHDR":
            w, h, depth, colour = struct.unpack(">IIBB", body[:10])
            assert (depth, colour) == (8, 0), (depth, colour)
        elif tag == b"IDAT":
            idat += body
        pos += 12 + n
    raw, rows, prev = zlib.decompress(idat), [], bytearray(w)
    for y in range(h):
        f, line = raw[y * (w + 1)], bytearray(raw[y * (w + 1) + 1:(y + 1) * (w + 1)])
        for x in range(w):
            a = line[x - 1] if x else 0
            b = prev[x]
            c = prev[x - 1] if x else 0
            if f == 1: line[x] = (line[x] + a) & 255
            elif f == 2: line[x] = (line[x] + b) & 255
            elif f == 3: line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line)); prev = line
    return b"".join(rows)
def npy_f32(path):
    d = open(path, "rb").read()
    hlen = struct.unpack("<H", d[8:10])[0]
    assert b"'<f4'" in d[10:10 + hlen], d[10:10 + hlen]
    body = d[10 + hlen:]
    return struct.unpack(f"<{len(body) // 4}f", body)
learned, tensor = png_grey8(sys.argv[1]), png_grey8(sys.argv[2])
det, noise = npy_f32(sys.argv[3]), npy_f32(sys.argv[4])
assert len(learned) == len(det) == len(noise) == len(tensor), (len(learned), len(det))
assert set(learned) <= {0, 255}, "mask values other than 0 and 255"
expected = [255 if a > b else 0 for a, b in zip(det, noise)]
wrong = sum(m != e for m, e in zip(learned, expected))
kept = sum(m == 255 for m in learned)
assert wrong == 0, f"{wrong} pixels differ from P(I|occupied) > P(I|empty)"
assert 0 < kept < len(learned), f"degenerate mask: {kept} of {len(learned)}"
assert learned != tensor, "the learned mask equals the tensor chain's: model.kind ignored"
said = int(re.search(r": (\d+) of \d+ pixels are returns", open(sys.argv[5]).read()).group(1))
bayes = int(re.search(r": (\d+) of \d+ pixels more likely", open(sys.argv[6]).read()).group(1))
assert said == kept == bayes, (said, kept, bayes)
print(f"detect, model.kind learned: {kept} of {len(learned)} pixels, equal to bayes-image's detections > noise")
PY
[ $? -eq 0 ] || fail "learned detect mask"

# A learned model for another sensor size is refused naming the config file and field.
sed -e 's/range_bins: 120/range_bins: 100/' test/dataset.yaml > other_sonar.yaml
python3 - "$IMG" other.png <<'PY'
import struct, sys, zlib
w, h = 64, 100
def chunk(tag, data):
    return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data))
rows = b"".join(b"\0" + bytes(20 for _ in range(w)) for _ in range(h))
open(sys.argv[2], "wb").write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0))
                              + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))
PY
grep -q "range_bins: 100" other_sonar.yaml || fail "could not make the 100-bin sensor"
if "$BIN" detect other.png --sonar other_sonar.yaml -c conf/learned.yaml -o other_mask.png 2>other.err >/dev/null; then
  fail "detect accepted a learned model of another image size"
fi
grep -q "conf/learned.yaml: model.learned_model_file" other.err && grep -q "100 range bins" other.err \
  || fail "unclear refusal: $(cat other.err)"
[ ! -e other_mask.png ] || fail "a mask was written for a refused model"
echo "ok: learned chain mapped and evaluated; detect follows model.kind"
