#!/usr/bin/env bash
# Every row of docs/bad_input.md, run against the `sonarmap` program: each bad input must fail with
# the documented exit code (never a signal), a message naming the file, line or field, no output
# left behind (not even an empty folder or a temporary file); each accepted variant must give the
# same map as the plain input. At the end, the rows of the table and the cases run here must be the
# same set, so the table cannot promise a case that is not tested.
# $1 = sonarmap binary, $2 = source dir, $3 = build dir.
set -euo pipefail
BIN="$1"; SRC="$2"; BUILD="$3"
PNG="$SRC/tests/data/png"
TABLE="$SRC/docs/bad_input.md"
[ -f "$PNG/grey8.png" ] && [ -f "$TABLE" ] || { echo "FAIL: missing $PNG or $TABLE"; exit 1; }
WORK="$(mktemp -d "$BUILD/bad_input.XXXXXX")"
trap 'rm -rf "$WORK"' EXIT
ran=()
fail() { echo "FAIL: $*"; exit 1; }

# A valid dataset: one 13-beam × 20-bin 8-bit sonar, 3 poses, 2 frames (images = the grey8 fixture).
GOOD="$WORK/good"
mkdir -p "$GOOD/images"
cat > "$GOOD/dataset.yaml" <<'EOF'
format: sonarmap-dataset/1
world_frame: ENU
sensors:
  - id: s
    beams: 13
    range_bins: 20
    range_min_m: 0.5
    range_max_m: 5.0
    fov_deg: 60
    elevation_aperture_deg: 12
    intensity_bits: 8
EOF
printf 't,x,y,z,qw,qx,qy,qz\n0,0,0,1,1,0,0,0\n1,0.1,0,1,1,0,0,0\n2,0.2,0,1,1,0,0,0\n' > "$GOOD/poses.csv"
printf 't,sensor,image\n0.5,s,images/0.png\n1.5,s,images/1.png\n' > "$GOOD/frames.csv"
cp "$PNG/grey8.png" "$GOOD/images/0.png"
cp "$PNG/grey8.png" "$GOOD/images/1.png"
"$BIN" map "$GOOD" -o "$WORK/reference" -q --voxels-csv >/dev/null || fail "the valid dataset does not map"
[ "$(wc -l < "$WORK/reference/voxels.csv")" -gt 10 ] || fail "the valid dataset maps to (almost) nothing"

DS="$WORK/ds"
OUT="$WORK/out"
fresh() { rm -rf "$DS"; cp -r "$GOOD" "$DS"; }
# set_line FILE N TEXT: replaces line N of FILE.
set_line() { sed -i "$2s|.*|$3|" "$1"; }

# expect ID CODE NEEDLE... -- COMMAND...
expect() {
  local id="$1" code="$2"; shift 2
  local needles=()
  while [ "$1" != "--" ]; do needles+=("$1"); shift; done
  shift
  local rc=0
  "$@" >"$WORK/stdout" 2>"$WORK/stderr" </dev/null || rc=$?
  [ "$rc" -lt 128 ] || { cat "$WORK/stderr"; fail "$id: killed by signal $((rc - 128))"; }
  [ "$rc" -eq "$code" ] || { cat "$WORK/stderr"; fail "$id: exit $rc, expected $code"; }
  local n
  for n in "${needles[@]}"; do
    grep -qF -- "$n" "$WORK/stderr" || { cat "$WORK/stderr"; fail "$id: the message lacks '$n'"; }
  done
  [ ! -e "$OUT" ] || fail "$id: left output behind: $(find "$OUT" | head)"
  local left
  left="$(find "$WORK" -name '*.tmp-*' | head -3)"
  [ -z "$left" ] || fail "$id: left temporary files: $left"
  ran+=("$id")
  echo "ok   $id (exit $rc): $(tr '\n' ' ' < "$WORK/stderr" | cut -c1-220)"
}

# accept ID: maps $DS and requires exactly the reference map (voxels.csv holds every voxel's bits).
accept() {
  local id="$1"
  rm -rf "$OUT"
  "$BIN" map "$DS" -o "$OUT" -q --voxels-csv >/dev/null 2>"$WORK/stderr" || { cat "$WORK/stderr"; fail "$id: refused"; }
  cmp -s "$OUT/voxels.csv" "$WORK/reference/voxels.csv" || fail "$id: a different map than the plain input"
  rm -rf "$OUT"
  ran+=("$id")
  echo "ok   $id: same map as the plain grey PNG"
}

map_ds() { "$BIN" map "$DS" -o "$OUT" -q "$@"; }
IMG="$DS/images/0.png"

# --- PNG images ---
fresh; cp "$PNG/corrupt_crc.png" "$IMG"; expect png_corrupt 1 "$IMG" "CRC" -- map_ds
fresh; cp "$PNG/corrupt_data.png" "$IMG"; expect png_corrupt_data 1 "$IMG" "corrupt PNG" -- map_ds
fresh; cp "$PNG/truncated.png" "$IMG"; expect png_truncated 1 "$IMG" "truncated" -- map_ds
fresh; cp "$PNG/not_png.png" "$IMG"; expect png_not_png 1 "$IMG" "not a readable PNG" -- map_ds
fresh; cp "$PNG/grey8_interlaced.png" "$IMG"; accept png_interlaced
fresh; cp "$PNG/rgb_grey.png" "$IMG"; accept png_rgb_grey
fresh; cp "$PNG/palette_grey.png" "$IMG"; accept png_palette_grey
fresh; cp "$PNG/rgb_colour.png" "$IMG"; expect png_colour 1 "$IMG" "colour image" "row 0, column 0" -- map_ds
fresh; cp "$PNG/palette_colour.png" "$IMG"; expect png_palette_colour 1 "$IMG" "colour image" -- map_ds
fresh; cp "$PNG/huge_header.png" "$IMG"; expect png_huge 1 "$IMG" "60000 × 60000" "more than" -- map_ds
fresh; python3 "$PNG/make_pngs.py" grey8 "$IMG" 20 14; expect image_size 1 "$IMG" "14 × 20" "13 × 20" "frames.csv: line 2" -- map_ds
fresh; cp "$PNG/grey16.png" "$IMG"; expect bit_depth 1 "$IMG" "16-bit image" "intensity_bits 8" -- map_ds

# --- poses, YAML, times ---
fresh; set_line "$DS/poses.csv" 3 "1,nan,0,1,1,0,0,0"; expect pose_nan 1 "poses.csv: line 3: column 'x'" "finite" -- map_ds
fresh; set_line "$DS/poses.csv" 3 "1,0.1,0,inf,1,0,0,0"; expect pose_inf 1 "poses.csv: line 3: column 'z'" "finite" -- map_ds
fresh; sed -i 's/range_max_m: 5.0/range_max_m: .inf/' "$DS/dataset.yaml"
expect yaml_inf 1 "dataset.yaml" "range_max_m" "finite" -- map_ds
fresh; sed -i '/range_bins: 20/d' "$DS/dataset.yaml"
expect yaml_missing 1 "dataset.yaml" "range_bins" "missing" -- map_ds
fresh; printf 'map:\n  clamp_low: .nan\n' > "$WORK/nan.yaml"
expect config_nan 1 "nan.yaml" "clamp_low" -- map_ds -c "$WORK/nan.yaml"
fresh; printf 'model:\n  learned_model_file: "m\377.json"\n' > "$WORK/not_utf8.yaml"
expect config_not_utf8 1 "not_utf8.yaml: line 2" "0xff" "UTF-8" -- map_ds -c "$WORK/not_utf8.yaml"
fresh; set_line "$DS/poses.csv" 3 "1,0.1,0,1,0.9,0.1,0,0"; expect quaternion 1 "poses.csv: line 3" "not unit length" -- map_ds
fresh; set_line "$DS/poses.csv" 3 "0,0.1,0,1,1,0,0,0"; expect pose_time_duplicate 1 "poses.csv: line 3: column 't'" "strictly increasing" -- map_ds
fresh; set_line "$DS/poses.csv" 4 "0.5,0.2,0,1,1,0,0,0"; expect pose_time_backwards 1 "poses.csv: line 4: column 't'" "strictly increasing" -- map_ds
fresh; set_line "$DS/frames.csv" 3 "0.5,s,images/1.png"; expect frame_time_duplicate 1 "frames.csv: line 3: column 't'" "sensor 's'" "line 2" -- map_ds
fresh; set_line "$DS/frames.csv" 3 "7.5,s,images/1.png"; expect frame_outside_poses 1 "frames.csv: line 3" "no vehicle pose" -- map_ds
fresh; set_line "$DS/frames.csv" 3 "1.5,sidescan,images/1.png"; expect sensor_unknown 1 "frames.csv: line 3" "unknown sensor 'sidescan'" -- map_ds
fresh; printf 'sensors:\n  sidescan:\n    model: {lambda: 0.4}\n' > "$WORK/sensor.yaml"
expect config_sensor_unknown 1 "config sensors.sidescan" "no sensor 'sidescan'" -- map_ds -c "$WORK/sensor.yaml"

# --- configuration ---
# Source B's chain (model.kind learned): the model file must exist, be intact and fit the sensor.
fresh; mkdir -p "$WORK/learned/noise" "$WORK/learned/other"; cp "$GOOD/images/0.png" "$WORK/learned/noise/"
"$BIN" calibrate --noise "$WORK/learned/noise" --objects "$WORK/learned/noise" -o "$WORK/learned/fits.json" >/dev/null
python3 "$PNG/make_pngs.py" grey8 "$WORK/learned/other/0.png" 20 14
"$BIN" calibrate --noise "$WORK/learned/other" --objects "$WORK/learned/other" -o "$WORK/learned/other.json" >/dev/null
printf 'model:\n  kind: learned\n  learned_model_file: absent.json\n' > "$WORK/learned/missing.yaml"
expect learned_model_missing 1 "missing.yaml" "model.learned_model_file (line 3)" "absent.json" "cannot open" -- map_ds -c "$WORK/learned/missing.yaml"
printf 'model:\n  kind: learned\n  learned_model_file: other.json\n' > "$WORK/learned/other.yaml"
expect learned_model_size 1 "model.learned_model_file" "other.json" "14 beams × 20 range bins" "'s' has 13 beams × 20 range bins" -- map_ds -c "$WORK/learned/other.yaml"
sed 's/"floor":0.0001/"floor":0.0002/' "$WORK/learned/fits.json" > "$WORK/learned/edited.json"
printf 'model:\n  kind: learned\n  learned_model_file: edited.json\n' > "$WORK/learned/edited.yaml"
expect learned_model_edited 1 "edited.yaml" "model.learned_model_file" "edited.json" "checksum mismatch" -- map_ds -c "$WORK/learned/edited.yaml"
printf 'model:\n  kind: learned\n  learned_model_file: fits.json\n' > "$WORK/learned/fits.yaml"
"$BIN" map "$DS" -o "$OUT" -q -c "$WORK/learned/fits.yaml" >/dev/null 2>"$WORK/stderr" || { cat "$WORK/stderr"; fail "a fitting learned model is refused"; }
rm -rf "$OUT"

fresh; printf 'map:\n  voxel_sise_m: 0.1\n' > "$WORK/typo.yaml"
expect config_unknown_key 1 "typo.yaml" "line 2" "voxel_sise_m" "unknown key" -- map_ds -c "$WORK/typo.yaml"
fresh; printf 'format: sonarmap-dataset/1\ncolour: blue\n' > "$WORK/head.yaml"; tail -n +2 "$GOOD/dataset.yaml" >> "$WORK/head.yaml"
cp "$WORK/head.yaml" "$DS/dataset.yaml"; expect dataset_unknown_key 1 "dataset.yaml" "colour" "unknown key" -- map_ds
expect config_check_unknown_key 1 "typo.yaml" "voxel_sise_m" -- "$BIN" config --check "$WORK/typo.yaml"
fresh; printf 'map:\n  voxel_size_m: 0\n' > "$WORK/zero.yaml"
expect voxel_zero 1 "map.voxel_size_m" "positive" -- map_ds -c "$WORK/zero.yaml"
printf 'map:\n  voxel_size_m: -0.1\n' > "$WORK/negative.yaml"
expect voxel_negative 1 "map.voxel_size_m" "positive" -- map_ds -c "$WORK/negative.yaml"

# --- dimensions that would exhaust memory: refused before allocation ---
fresh; sed -i 's/beams: 13/beams: 100000/' "$DS/dataset.yaml"
expect sonar_too_large 1 "dataset.yaml" "beams" "65535" -- map_ds
# 2^26 pixels × 1001 levels = 67 G cells (268 GB): refused before the first image is read.
fresh; sed -i 's/beams: 13/beams: 4096/; s/range_bins: 20/range_bins: 16384/' "$DS/dataset.yaml"
printf 'model:\n  elevation_levels: 1001\npreprocess:\n  downsample: 1\n' > "$WORK/levels.yaml"
expect tensor_too_large 1 "sensor 's'" "model.elevation_levels" "1001 levels" -- map_ds -c "$WORK/levels.yaml"
# A learned model whose grid claims 70000 × 70000 cells, with a valid checksum so that the size check
# is what refuses it.
python3 - "$WORK/huge_model.json" <<'PY'
import json, sys
payload = {"grid": {"image_rows": 70000, "image_cols": 70000, "cell_range_bins": 1, "cell_beams": 1}}
text = json.dumps(payload, sort_keys=True, separators=(",", ":"))  # nlohmann::json::dump() of the payload
h = 14695981039346656037
for b in text.encode():
    h = ((h ^ b) * 1099511628211) % 2**64
doc = {"format": "sonarmap-learned-model", "version": 1, "checksum": "fnv1a64:%016x" % h, "payload": payload}
open(sys.argv[1], "w").write(json.dumps(doc))
PY
expect learned_model_too_large 1 "huge_model.json" "payload.grid" "image size 70000 × 70000" -- \
  "$BIN" bayes-image "$WORK/huge_model.json" "$PNG/grey8.png" -o "$OUT/bayes.png"

# --- files that do not exist or cannot be written ---
expect input_missing 1 "$WORK/no_such_dataset" -- "$BIN" map "$WORK/no_such_dataset" -o "$OUT" -q
fresh; rm "$DS/images/1.png"; expect image_missing 1 "$DS/images/1.png" -- map_ds
echo "a file" > "$WORK/plainfile"
expect output_unwritable 1 "$WORK/plainfile/out" "not a directory" -- "$BIN" map "$GOOD" -o "$WORK/plainfile/out" -q
fresh; expect export_unwritable 1 "$WORK/plainfile/map.ply" -- "$BIN" export "$WORK/reference/map.vdb" --format ply -o "$WORK/plainfile/map.ply"

# --- map files ---
expect map_foreign 1 "occupied.ply" "not an OpenVDB file" -- "$BIN" info "$WORK/reference/occupied.ply"
head -c 2000 "$WORK/reference/map.vdb" > "$WORK/truncated.vdb"
expect map_truncated 1 "truncated.vdb" -- "$BIN" info "$WORK/truncated.vdb"
cp "$WORK/reference/map.vdb" "$WORK/flipped.vdb"
size=$(stat -c %s "$WORK/flipped.vdb")
printf '\xff' | dd of="$WORK/flipped.vdb" bs=1 seek=$((size - 100)) conv=notrunc status=none
expect map_corrupt 1 "flipped.vdb" "checksum mismatch" -- "$BIN" info "$WORK/flipped.vdb"

# --- usage ---
expect usage_unknown_option 2 "--frobnicate" -- "$BIN" map "$GOOD" -o "$OUT" --frobnicate
expect usage_missing_argument 2 "dataset" -- "$BIN" map -o "$OUT"

# The table and this script cover the same cases (rows whose test is a C++ test are listed there
# with the test's name instead of a case here).
documented="$(grep -oE '^\| `[a-z0-9_]+` \| ' "$TABLE" | sed -E 's/^\| `([a-z0-9_]+)`.*/\1/' | sort)"
tested="$(printf '%s\n' "${ran[@]}" | sort)"
cpp_rows="$(grep -E '^\| `[a-z0-9_]+` \|.*\| C\+\+ `' "$TABLE" | sed -E 's/^\| `([a-z0-9_]+)`.*/\1/' | sort)"
expected="$(comm -23 <(echo "$documented") <(echo "$cpp_rows"))"
if [ "$expected" != "$tested" ]; then
  echo "documented but not run here:"; comm -23 <(echo "$expected") <(echo "$tested")
  echo "run here but not documented:"; comm -13 <(echo "$expected") <(echo "$tested")
  fail "docs/bad_input.md and tests/scripts/bad_input.sh disagree"
fi
echo "bad_input: ${#ran[@]} cases OK ($(echo "$cpp_rows" | grep -c . || true) more in C++ tests)"
