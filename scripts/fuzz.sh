#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) in build-fuzz and runs each for a bounded time
# with a seed corpus made from the real data. Environment: FUZZ_TIME (seconds per target, 60),
# BUILD_DIR (build-fuzz), JOBS (2). Crashes are written to $BUILD_DIR/fuzz/artifacts/.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${BUILD_DIR:-build-fuzz}"
FUZZ_TIME="${FUZZ_TIME:-60}"
DATA="$PWD/tests/data"
SAN="-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer"

CXX=clang++ cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSONARMAP_BUILD_FUZZERS=ON \
  -DSONARMAP_BUILD_TESTS=OFF -DSONARMAP_BUILD_BENCHMARKS=OFF -DCMAKE_CXX_FLAGS="$SAN" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
cmake --build "$BUILD_DIR" --target oculus_fuzz aris_fuzz -j "${JOBS:-2}"

corpus="$BUILD_DIR/fuzz/corpus"
mkdir -p "$corpus/oculus" "$corpus/aris" "$BUILD_DIR/fuzz/artifacts"
# Seeds: the real Oculus pings, a shrunken copy (4 range rows) so mutations stay fast, and a small
# two-frame ARIS file (there is no real .aris file in tests/data).
cp "$DATA/oculus_m1200d/one_ping_8bit.raw" "$corpus/oculus/"
python3 - "$DATA/oculus_m1200d/one_ping_8bit.raw" "$corpus" <<'PY'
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

status=0
for t in oculus aris; do
  echo "== ${t}_fuzz for ${FUZZ_TIME}s"
  "$BUILD_DIR/fuzz/${t}_fuzz" -max_total_time="$FUZZ_TIME" -max_len=262144 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$BUILD_DIR/fuzz/artifacts/${t}-" "$corpus/$t" 2>&1 | tail -n 25 || status=1
done
exit $status
