#!/usr/bin/env bash
# Map-quality regression on a reduced lakebed (source A's scene): simulate 12 of the 89 frames, map it
# with the DEFAULTS and with the front end they replaced (configs/pre_issue9_defaults.yaml: raw floor,
# detection before percentile pooling, log-odds sum, silent beams free to the maximum range), evaluate
# both against the ground truth with the honest metrics (docs/evaluation.md), and require the defaults
# to be the better map where issue 9 says they must be: fewer phantoms, a larger share of occupied
# voxels on the surface, fewer false objects. Recall is what the defaults pay for it (docs/detection.md
# §7); it has a guard, not a target. A third map, the defaults with elevation attribution off, must
# have a clearly higher phantom rate (docs/detection.md §8).
# $1 = sonarmap binary, $2 = source dir, $3 = build dir. Small enough for CI under ASan.
set -euo pipefail
SONARMAP="$1"
SRC="$2"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# shellcheck source=lib/lakebed_vs_pre_issue9.sh
. "$SRC/tests/scripts/lib/lakebed_vs_pre_issue9.sh"
lakebed_vs_pre_issue9 "$SONARMAP" "$SRC" "$WORK" 12
