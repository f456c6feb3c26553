#!/usr/bin/env bash
# libFuzzer targets (clang, ASan + UBSan), about 20 s each; longer runs are recorded in the docs.
# FUZZ_TARGETS lists the targets CI runs (scripts/fuzz.sh alone runs every target of fuzz/README.md).
set -euo pipefail
FUZZ_TIME="${FUZZ_TIME:-20}" FUZZ_TARGETS="${FUZZ_TARGETS:-oculus aris}" bash scripts/fuzz.sh
