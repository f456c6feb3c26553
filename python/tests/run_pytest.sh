#!/usr/bin/env bash
# Runs one pytest file of the sonarmap Python module (registered in CTest by tests/CMakeLists.txt).
# $1 test file, $2 sonarmap CLI, $3 source dir, $4 Python interpreter, $5 module dir (empty: not
# built), $6 why it was not built. Exit 77 = skipped, with the reason on stdout.
set -euo pipefail
test_file="$1"; cli="$2"; src="$3"; python="${4:-}"; module_dir="${5:-}"; reason="${6:-}"
if [ -z "$module_dir" ]; then
  echo "skipped: the sonarmap Python module is not built in this build (${reason:-unknown reason})"
  exit 77
fi
if ! "$python" -c "import pytest, numpy" 2>/dev/null; then
  echo "skipped: $python lacks pytest or numpy (Debian: python3-pytest python3-numpy)"
  exit 77
fi
export PYTHONPATH="$module_dir${PYTHONPATH:+:$PYTHONPATH}" SONARMAP_CLI="$cli" SONARMAP_SOURCE_DIR="$src"
export MPLBACKEND=Agg  # headless: the example plots to files
exec "$python" -m pytest -q -p no:cacheprovider "$test_file"
