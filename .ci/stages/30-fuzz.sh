#!/usr/bin/env bash
# libFuzzer targets (clang, ASan + UBSan): every target of fuzz/README.md, 20 s each from its
# committed corpus (8 targets: 160 s of fuzzing after the build; docs/ci.md has the measured stage
# time). Longer runs and the coverage they reached are recorded in docs/fuzzing.md.
# FUZZ_TARGETS="oculus aris" runs only those; FUZZ_TIME=60 gives each target a minute.
set -euo pipefail
FUZZ_TIME="${FUZZ_TIME:-20}" bash scripts/fuzz.sh
