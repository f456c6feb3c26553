#!/usr/bin/env bash
# sonarmap tensor: outputs for the built-in example and for files; bad input exits non-zero with a
# message naming the problem, and leaves no output behind.
set -euo pipefail
cli="$1"; src="$2"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$cli" tensor --example -o "$work/ex/t.npy" --png "$work/ex/png" --downsample 1 >/dev/null
[ -s "$work/ex/t.npy" ] && [ -s "$work/ex/t.json" ] && [ -s "$work/ex/png/level_05.png" ] || fail "example outputs missing"
/usr/bin/python3 - "$work/ex/t.npy" "$work/ex/t.json" <<'PY'
import json, sys, numpy as np
a = np.load(sys.argv[1]); j = json.load(open(sys.argv[2]))
assert a.dtype == np.float32 and list(a.shape) == j["shape"], (a.shape, j["shape"])
assert len(j["axes"]["range_bin_centres_m"]) == a.shape[1] and len(j["axes"]["beam_azimuths_rad"]) == a.shape[2]
assert len(j["axes"]["elevation_levels_rad"]) == a.shape[0]
# No carving lowers nothing but the first-return free space: exactly −4 (the default) far in front of a
# beam's first return, never below it.
assert a.max() > 0.5 and abs(a.min() + 4.0) < 1e-6, (a.min(), a.max())
assert j["parameters"]["lambda"] == 0.5 and j["returns"] > 100
assert j["parameters"]["first_return_free_log_odds"] == 4.0, j["parameters"]
PY
# --first-return-free 0 is source A's model: no carving never goes below the prior.
"$cli" tensor --example -o "$work/a/t.npy" --downsample 1 --first-return-free 0 >/dev/null
/usr/bin/python3 -c "import numpy as np, sys; a = np.load(sys.argv[1]); assert a.min() >= 0.0 and a.max() > 0.5, a.min()" "$work/a/t.npy" \
  || fail "--first-return-free 0 is not source A's model"

# Files: write a sonar YAML and a 16 × 8 image with one return.
cat > "$work/sonar.yaml" <<'Y'
id: s
beams: 8
range_bins: 16
range_min_m: 0.5
range_max_m: 4.5
fov_deg: 40
elevation_aperture_deg: 12
intensity_bits: 8
Y
/usr/bin/python3 - "$work/img.png" 8 16 <<'PY'
import sys, zlib, struct
path, w, h = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
rows = b"".join(b"\x00" + bytes(200 if (y == 8 and x == 4) else 0 for x in range(w)) for y in range(h))
def chunk(t, d): return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
open(path, "wb").write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0)) +
                       chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))
PY
# One isolated return: the default noise-floor detector's neighbour test takes it for a noise spike,
# so the raw floor passes it.
"$cli" tensor --sonar "$work/sonar.yaml" --image "$work/img.png" --mode carving --levels 5 --downsample 1 --detector floor \
  -o "$work/f/t.npy" >/dev/null
/usr/bin/python3 -c "import numpy as np,sys; a=np.load(sys.argv[1]); assert a.shape==(5,16,8) and a.min()<0<a.max()" "$work/f/t.npy"

# Bad input: image size not matching the sonar.
sed -i 's/beams: 8/beams: 9/; s/fov_deg: 40/fov_deg: 45/' "$work/sonar.yaml"
if "$cli" tensor --sonar "$work/sonar.yaml" --image "$work/img.png" -o "$work/bad/t.npy" 2>"$work/err"; then fail "size mismatch accepted"; fi
grep -q "img.png" "$work/err" || fail "error does not name the image: $(cat "$work/err")"
[ ! -e "$work/bad/t.npy" ] || fail "output written despite the error"
# Bad YAML: unknown key, with its line.
printf 'id: s\nbeams: 8\nrange_bins: 16\nrange_max_m: 4\nfov_deg: 40\nelevation_aperture_deg: 12\nwidth: 3\n' > "$work/sonar.yaml"
if "$cli" tensor --sonar "$work/sonar.yaml" --image "$work/img.png" -o "$work/bad/t.npy" 2>"$work/err"; then fail "unknown key accepted"; fi
grep -q "width" "$work/err" && grep -q "line 7" "$work/err" || fail "error does not name key and line: $(cat "$work/err")"
# Unreadable image.
if "$cli" tensor --sonar "$work/sonar.yaml" --image "$work/missing.png" -o "$work/bad/t.npy" 2>/dev/null; then fail "missing image accepted"; fi
echo "tensor CLI: all checks passed"
