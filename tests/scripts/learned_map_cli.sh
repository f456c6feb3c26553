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
echo "ok: learned chain mapped and evaluated"
