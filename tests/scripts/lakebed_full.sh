#!/usr/bin/env bash
# The lakebed at its own size (89 frames, `sonarmap simulate lakebed` without --frames), mapped with the
# DEFAULTS and with the front end they replaced (configs/pre_issue9_defaults.yaml), both evaluated with
# the honest metrics: the defaults must have the lower phantom rate, the higher surface precision and
# fewer false objects, and keep most of the old recall; and a phantom rate clearly below the same
# defaults with elevation attribution off (docs/detection.md §8). It replaces the earlier issue's solid-inclusive
# F1 >= 0.8, a figure that counted every voxel inside a solid as correct (docs/evaluation.md). Issue 9's
# own targets (phantom rate <= 2 %, recall >= 0.85, every object, no false one) are NOT met yet and are
# reported, not asserted (docs/detection.md §7). Skipped (exit 77) in sanitizer builds, where the
# 89-frame maps take ~20 min each; lakebed_quality.sh covers them with 12 frames.
# $1 = sonarmap binary, $2 = source dir, $3 = build dir.
set -euo pipefail
SONARMAP="$1" SRC="$2" BUILD="$3"
if grep -q "^SONARMAP_SANITIZE:BOOL=ON" "$BUILD/CMakeCache.txt" 2>/dev/null; then
  echo "skipped: sanitizer build"
  exit 77
fi
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# shellcheck source=lib/lakebed_vs_pre_issue9.sh
. "$SRC/tests/scripts/lib/lakebed_vs_pre_issue9.sh"
lakebed_vs_pre_issue9 "$SONARMAP" "$SRC" "$WORK" 0
