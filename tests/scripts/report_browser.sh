#!/usr/bin/env bash
# The report in a real browser: headless Debian Chromium (WebGL through SwiftShader), driven by
# playwright-core from npm (web/test/check_report.mjs), opens a generated report and checks the 3-D
# view (many colours, changes when the camera moves), every plot and image, and a clean console.
# Screenshots go to $3/report_screenshots. Skipped (77) when Chromium or the npm packages are absent.
# $1 = sonarmap binary, $2 = source dir, $3 = build dir.
set -euo pipefail
SONARMAP="$1"; SRC="$2"; BUILD="$3"
# The browser part exercises Node and Chromium, not our code: one run, in the optimized build
# (script.report_cli covers the report's C++ under the sanitizers).
if grep -q "^SONARMAP_SANITIZE:BOOL=ON" "$BUILD/CMakeCache.txt" 2>/dev/null; then
  echo "SKIP: sanitizer build (the browser test runs in the optimized build)"; exit 77
fi
CHROMIUM="${CHROMIUM:-/usr/bin/chromium}"
[ -x "$CHROMIUM" ] || { echo "SKIP: $CHROMIUM not installed (scripts/setup.sh installs it)"; exit 77; }
[ -d "$SRC/web/node_modules/playwright-core" ] || { echo "SKIP: web/node_modules missing (scripts/setup.sh runs npm ci)"; exit 77; }
command -v node >/dev/null || { echo "SKIP: node not installed"; exit 77; }
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
"$SONARMAP" simulate lakebed -o "$WORK/ds" --frames 6 -q >/dev/null
"$SONARMAP" map "$WORK/ds" -o "$WORK/m" -q >/dev/null
"$SONARMAP" evaluate "$WORK/m" --ground-truth "$WORK/ds" --json "$WORK/m/evaluation.json" >/dev/null
"$SONARMAP" report "$WORK/m" --dataset "$WORK/ds" >/dev/null
CHROMIUM="$CHROMIUM" node "$SRC/web/test/check_report.mjs" "$WORK/m/report.html" "$BUILD/report_screenshots"
