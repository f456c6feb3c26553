#!/usr/bin/env bash
# Installs sonarmap into a temporary prefix and builds + runs a consumer project against it.
set -euo pipefail
cli="$1"; src="$2"; build="$3"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
# A sanitized sonarmap needs a sanitized consumer (the ASan runtime must come first).
flags=""
grep -q "^SONARMAP_SANITIZE:BOOL=ON" "$build/CMakeCache.txt" && flags="-fsanitize=address,undefined"
cmake -S "$src/tests/consumer" -B "$work/build" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" \
      -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" >/dev/null
cmake --build "$work/build" >/dev/null
"$work/build/consumer"
# The metrics component alone pulls in neither Embree nor assimp (issue 11).
"$work/build/eval_consumer"
if ldd "$work/build/eval_consumer" | grep -Ei 'embree|assimp|openvdb|octomap'; then
  echo "FAIL: eval_consumer (sonarmap::eval only) loads a simulator or file-format library" >&2
  exit 1
fi
# The installed CLI runs from its prefix too.
"$work/prefix/bin/sonarmap" --version
