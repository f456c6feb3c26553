#!/usr/bin/env bash
# The report's 3-D voxel mesh (web/src/viewer3d.js) against hand-counted faces and vertices
# (web/test/viewer_geometry.mjs), in Node.js with three.js from web/node_modules. Skipped (77) when
# Node.js or the npm packages are absent. $1 = sonarmap binary (unused), $2 = source dir, $3 = build dir.
set -euo pipefail
SRC="$2"
command -v node >/dev/null || { echo "SKIP: node not installed (scripts/setup.sh installs it)"; exit 77; }
[ -d "$SRC/web/node_modules/three" ] || { echo "SKIP: web/node_modules missing (scripts/setup.sh runs npm ci)"; exit 77; }
node "$SRC/web/test/viewer_geometry.mjs"
