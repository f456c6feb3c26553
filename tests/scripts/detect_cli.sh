#!/usr/bin/env bash
# sonarmap detect: the mask has the input's size and only 0/255, a dataset.yaml works as --sonar, the
# default noise-floor detector keeps far fewer pixels of a 16-bit image than source A's raw floor, and a
# 16-bit image for a sensor declared 8-bit is refused (detect and map) naming the file and the depth.
# $1 = sonarmap binary, $2 = source dir, $3 = build dir.
set -euo pipefail
SONARMAP="$1"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$SONARMAP" simulate bridge -o "$WORK/b" --frames 1 -q >/dev/null || fail "simulate failed"
IMG="$WORK/b/images/horizontal/$(ls "$WORK/b/images/horizontal" | head -1)"
printf 'preprocess: {detector: floor, floor_threshold: 30}\n' >"$WORK/raw.yaml"
out=$("$SONARMAP" detect "$IMG" --sonar "$WORK/b/dataset.yaml" --sensor horizontal -c "$WORK/raw.yaml" -o "$WORK/raw.png") \
  || fail "detect (raw floor) failed"
echo "$out"
# 400 range bins × 256 beams
echo "$out" | grep -q " of 102400 pixels" || fail "mask is not 400 x 256: $out"
nf=$("$SONARMAP" detect "$IMG" --sonar "$WORK/b/dataset.yaml" --sensor horizontal -o "$WORK/nf.png") \
  || fail "detect (default: noise floor) failed"
echo "$nf"
raw_kept=$(echo "$out" | sed -E 's/.*: ([0-9]+) of.*/\1/')
nf_kept=$(echo "$nf" | sed -E 's/.*: ([0-9]+) of.*/\1/')
# The raw floor of 30 keeps nearly every pixel of a 16-bit image (noise ~2000); the noise floor a few %.
[ "$raw_kept" -gt 95000 ] || fail "raw floor kept only $raw_kept pixels of the 16-bit image"
[ "$nf_kept" -gt 0 ] && [ "$nf_kept" -lt 10000 ] || fail "noise floor kept $nf_kept pixels"
# The DIDSON first-return steps (configs/didson_first_return.yaml) only remove returns of the default's
# mask: a higher k, an envelope over fewer bands (thresholds >=), then steps that clear pixels.
"$SONARMAP" config --check "$2/configs/didson_first_return.yaml" >/dev/null || fail "configs/didson_first_return.yaml is not valid"
dd=$("$SONARMAP" detect "$IMG" --sonar "$WORK/b/dataset.yaml" --sensor horizontal -c "$2/configs/didson_first_return.yaml" \
  -o "$WORK/dd.png") || fail "detect (didson_first_return) failed"
dd_kept=$(echo "$dd" | sed -E 's/.*: ([0-9]+) of.*/\1/')
[ "$dd_kept" -gt 0 ] && [ "$dd_kept" -le "$nf_kept" ] || fail "didson_first_return kept $dd_kept pixels, the default $nf_kept"
python3 - "$WORK/nf.png" <<'PY' || fail "mask values"
import struct, sys, zlib
d = open(sys.argv[1], 'rb').read()
w, h, bd, ct = struct.unpack('>IIBB', d[16:26])
assert (w, h, bd, ct) == (256, 400, 8, 0), (w, h, bd, ct)
PY
"$SONARMAP" detect "$IMG" --sonar "$WORK/b/dataset.yaml" -o "$WORK/x.png" 2>"$WORK/err" && fail "two sensors without --sensor accepted"
grep -q -- "--sensor" "$WORK/err" || fail "no hint to --sensor: $(cat "$WORK/err")"

# A 16-bit image for a sensor declared 8-bit.
sed 's/intensity_bits: 16/intensity_bits: 8/' "$WORK/b/dataset.yaml" >"$WORK/eight.yaml"
"$SONARMAP" detect "$IMG" --sonar "$WORK/eight.yaml" --sensor horizontal -o "$WORK/y.png" 2>"$WORK/err" \
  && fail "16-bit image accepted for an 8-bit sensor"
grep -q "16-bit image" "$WORK/err" && grep -q "declared 8-bit" "$WORK/err" && grep -q "$(basename "$IMG")" "$WORK/err" \
  || fail "unclear refusal: $(cat "$WORK/err")"
[ ! -e "$WORK/y.png" ] || fail "a mask was written for a refused image"
cp "$WORK/eight.yaml" "$WORK/b/dataset.yaml"
"$SONARMAP" map "$WORK/b" -o "$WORK/m" -q 2>"$WORK/err" >/dev/null && fail "map accepted 16-bit images for 8-bit sensors"
grep -q "declared 8-bit" "$WORK/err" || fail "map: unclear refusal: $(cat "$WORK/err")"
echo "detect_cli: ok"
