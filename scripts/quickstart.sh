#!/usr/bin/env bash
# The main job on a built-in example: installs dependencies, builds, then runs `sonarmap demo`:
#   1. simulates source B's bridge scene (a horizontal and a vertical sonar; `sonarmap demo --scenario
#      lakebed` for source A's),
#   2. maps it at the defaults (0.25 m voxels, in example_out/map_config.yaml), builds the ESDF and
#      plans the passage under the bridge,
#   3. evaluates the map against the simulator's ground truth,
#   4. writes example_out/report.html (static: open it from disk, or `sonarmap view example_out`).
# Everything goes to example_out/ (or the folder given as $1). FRAMES (default: the scenario's 62 pings per sonar) sets the run length.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
OUT="${1:-example_out}"
args=(demo -o "$OUT")
[ -n "${FRAMES:-}" ] && args+=(--frames "$FRAMES")
./build/bin/sonarmap "${args[@]}"
