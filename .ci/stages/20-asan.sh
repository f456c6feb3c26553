#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer: unit tests and shrunk scenarios. Optimized, without
# debug info or benchmarks, to stay inside CI's time; scenario-sized tests skip themselves here
# (exit 77, "skipped: sanitizer build"), since mapping runs about 11x slower under ASan.
set -euo pipefail
BUILD_DIR=build-asan BUILD_TYPE=Release SANITIZE=ON CMAKE_ARGS="-DSONARMAP_BUILD_BENCHMARKS=OFF" bash scripts/test.sh
