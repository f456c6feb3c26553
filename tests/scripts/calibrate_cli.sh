#!/usr/bin/env bash
# `sonarmap calibrate` and `sonarmap bayes-image` on a few real DIDSON frames: outputs exist with
# the right format, and bad input fails with a message naming the file.
# $1 = sonarmap binary, $2 = source dir, $3 = build dir.
set -euo pipefail
BIN="$1"; SRC="$2"; BUILD="$3"
DATA="$SRC/tests/data/didson_hull"
# The data is part of the checkout (tests/data/README.md): its absence is a failure, not a skip.
[ -d "$DATA/background" ] && [ -d "$DATA/test" ] || { echo "FAIL: test data missing: $DATA"; exit 1; }
WORK="$(mktemp -d "$BUILD/calibrate_cli.XXXXXX")"
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
# PNG bit depth = byte 24 of the file (IHDR).
bitdepth() { od -An -tu1 -j24 -N1 "$1" | tr -d ' '; }
# Runs a command that must fail; its stderr must contain $1.
must_fail() {
  local needle="$1"; shift
  if "$@" >"$WORK/out.txt" 2>"$WORK/err.txt"; then fail "expected failure: $*"; fi
  grep -qF -- "$needle" "$WORK/err.txt" || { cat "$WORK/err.txt"; fail "error message lacks '$needle': $*"; }
}

mkdir -p "$WORK/noise" "$WORK/objects"
# A glob, not `ls | head`: under pipefail, ls dies of SIGPIPE when head stops reading.
background=("$DATA/background/"*.png)
cp "${background[@]:0:12}" "$WORK/noise/"
cp "$DATA/test/"*_raw.png "$WORK/objects/"
IMG="$DATA/test/1468970745714629_raw.png"

# Per-pixel and 8 × 4 cells.
# Output goes to a file first: `cmd | grep -q` under pipefail fails at random when grep exits early.
"$BIN" calibrate --noise "$WORK/noise" --objects "$WORK/objects" -o "$WORK/model.json" >"$WORK/summary.txt"
grep -q "12 noise images, 5 object images" "$WORK/summary.txt" \
  || fail "calibrate summary"
"$BIN" calibrate --noise "$WORK/noise" --objects "$WORK/objects" -o "$WORK/model8x4.json" --cell 8,4 --bins 8bit:32 \
  --negatives shift --fallback uniform >/dev/null
grep -q '"sonarmap-learned-model"' "$WORK/model.json" || fail "model format tag"
"$BIN" bayes-image "$WORK/model.json" "$IMG" -o "$WORK/bayes.png" --detection "$WORK/det.png" --noise "$WORK/noise.npy" >/dev/null
"$BIN" bayes-image "$WORK/model8x4.json" "$IMG" -o "$WORK/out/bayes8x4.png" --detection "$WORK/out/det.npy" >/dev/null
for f in bayes.png det.png noise.npy out/bayes8x4.png out/det.npy; do [ -s "$WORK/$f" ] || fail "missing $f"; done
[ "$(bitdepth "$WORK/bayes.png")" = 8 ] || fail "Bayesian image is not 8-bit"
[ "$(bitdepth "$WORK/det.png")" = 16 ] || fail "detection image is not 16-bit"
[ "$(head -c 6 "$WORK/noise.npy" | tail -c 5)" = "NUMPY" ] || fail "noise.npy is not .npy"
# 512 × 96 float32 + header.
[ "$(stat -c %s "$WORK/out/det.npy")" -ge $((512 * 96 * 4)) ] || fail "det.npy too small"

# Bad input.
mkdir -p "$WORK/empty"
must_fail "$WORK/empty" "$BIN" calibrate --noise "$WORK/empty" --objects "$WORK/objects" -o "$WORK/x.json"
must_fail "$WORK/missing" "$BIN" calibrate --noise "$WORK/missing" --objects "$WORK/objects" -o "$WORK/x.json"
mkdir -p "$WORK/mixed" && cp "$WORK/noise/"*.png "$WORK/mixed/"
# An 8-bit grey PNG of another size (320 x 480, the shape of an ARIS fan image), written here with
# Python's zlib so that no image of unknown licence is needed.
OTHER="$WORK/other_size_320x480.png"
python3 - "$OTHER" <<'PY'
import struct, sys, zlib
w, h = 320, 480
def chunk(tag, data):
    return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data))
rows = b"".join(b"\0" + bytes((x + y) % 256 for x in range(w)) for y in range(h))
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0)) \
    + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b"")
open(sys.argv[1], "wb").write(png)
PY
cp "$OTHER" "$WORK/mixed/zz_other_size.png"
must_fail "zz_other_size.png" "$BIN" calibrate --noise "$WORK/mixed" --objects "$WORK/objects" -o "$WORK/x.json"
mkdir -p "$WORK/broken" && cp "$WORK/noise/"*.png "$WORK/broken/" && echo "not a png" > "$WORK/broken/zz_broken.png"
must_fail "zz_broken.png" "$BIN" calibrate --noise "$WORK/broken" --objects "$WORK/objects" -o "$WORK/x.json"
must_fail "--cell" "$BIN" calibrate --noise "$WORK/noise" --objects "$WORK/objects" -o "$WORK/x.json" --cell 0,4
must_fail "--bins" "$BIN" calibrate --noise "$WORK/noise" --objects "$WORK/objects" -o "$WORK/x.json" --bins nonsense
[ ! -e "$WORK/x.json" ] || fail "a failed calibrate left an output"
must_fail "other_size_320x480.png" "$BIN" bayes-image "$WORK/model.json" "$OTHER" -o "$WORK/y.png"
head -c 1000 "$WORK/model.json" > "$WORK/truncated.json"
must_fail "truncated.json" "$BIN" bayes-image "$WORK/truncated.json" "$IMG" -o "$WORK/y.png"
sed 's/"floor":0.0001/"floor":0.0002/' "$WORK/model.json" > "$WORK/edited.json"
must_fail "checksum mismatch" "$BIN" bayes-image "$WORK/edited.json" "$IMG" -o "$WORK/y.png"
must_fail "nothing.png" "$BIN" bayes-image "$WORK/model.json" "$WORK/nothing.png" -o "$WORK/y.png"
must_fail ".tif" "$BIN" bayes-image "$WORK/model.json" "$IMG" -o "$WORK/y.png" --detection "$WORK/det.tif"
[ ! -e "$WORK/y.png" ] || fail "a failed bayes-image left an output"
echo "calibrate_cli: OK"
