#!/usr/bin/env bash
# libFuzzer targets (clang, ASan + UBSan), about 20 s each; longer runs are recorded in the docs.
set -euo pipefail
FUZZ_TIME="${FUZZ_TIME:-20}" bash scripts/fuzz.sh
