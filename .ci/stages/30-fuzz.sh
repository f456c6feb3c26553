#!/usr/bin/env bash
# libFuzzer targets (clang, ASan + UBSan): every target of fuzz/README.md, 20 s each from its
# committed corpus (8 targets: 160 s of fuzzing after the build; docs/ci.md has the measured stage
# time). Longer runs and the coverage they reached are recorded in docs/fuzzing.md.
# FUZZ_TARGETS="oculus aris" runs only those; FUZZ_TIME=60 gives each target a minute.
# The seed comes from the commit: a run on the same commit tries the same inputs in the same order
# (a finding is reproduced with the FUZZ_SEED it prints), and each new commit explores new ones.
set -euo pipefail
if [ -z "${FUZZ_SEED:-}" ] && commit="$(git rev-parse HEAD 2>/dev/null)"; then
  FUZZ_SEED=$((16#${commit:0:7}))
  export FUZZ_SEED
fi
echo "fuzz seed: ${FUZZ_SEED:-random} (reproduce one target: FUZZ_SEED=${FUZZ_SEED:-N} FUZZ_TARGETS=TARGET bash scripts/fuzz.sh)"
FUZZ_TIME="${FUZZ_TIME:-20}" bash scripts/fuzz.sh
