#!/usr/bin/env bash
# The main job on a built-in example: installs dependencies, builds, then runs `sonarmap demo`:
#   1. simulates source A's lakebed scene (30 frames; `sonarmap demo --scenario bridge` for source B's),
#   2. maps it at the defaults, builds the ESDF and plans a route through it,
#   3. evaluates the map against the simulator's ground truth,
#   4. writes example_out/report.html (static: open it from disk, or `sonarmap view example_out`).
# Everything goes to example_out/ (or the folder given as $1). FRAMES (default 30) sets the run length.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
OUT="${1:-example_out}"
args=(demo -o "$OUT")
[ -n "${FRAMES:-}" ] && args+=(--frames "$FRAMES")
./build/bin/sonarmap "${args[@]}"
