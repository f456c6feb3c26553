#!/usr/bin/env bash
# `cmake --install` puts the sonarmap Python module into the prefix, and it imports from there
# (its RPATH finds the installed libraries, not the build tree's).
set -euo pipefail
cli="$1"; src="$2"; build="$3"
module_dir="$(sed -n 's/^SONARMAP_PYTHON_INSTALL_DIR:STRING=//p' "$build/CMakeCache.txt")"
python="$(sed -n 's/^Python_EXECUTABLE:FILEPATH=//p' "$build/CMakeCache.txt")"
if [ -z "$module_dir" ] || ! ls "$build"/python/sonarmap*.so >/dev/null 2>&1; then
  echo "skipped: the sonarmap Python module is not built in this build"
  exit 77
fi
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
ls "$work/prefix/$module_dir"/sonarmap*.so >/dev/null
# The libraries it loads must be the prefix's (/proc/self/maps), not the build tree's.
env -u LD_LIBRARY_PATH PYTHONPATH="$work/prefix/$module_dir" "$python" - "$work/prefix" <<'PY'
import sys, sonarmap
prefix = sys.argv[1]
assert sonarmap.__file__.startswith(prefix), sonarmap.__file__
maps = [l.split()[-1] for l in open("/proc/self/maps") if "libsonarmap" in l]
assert maps and all(m.startswith(prefix) for m in maps), maps
m = sonarmap.OccupancyMap()
print("installed module", sonarmap.__file__, "loads", sorted(set(maps))[0])
PY
