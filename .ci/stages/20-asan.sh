#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer: unit tests and shrunk scenarios. Optimized, without
# debug info or benchmarks, to stay inside CI's time; scenario-sized tests skip themselves here
# (exit 77, "skipped: sanitizer build"), since mapping runs about 11x slower under ASan.
# The ROS 1 parts (ros/) are tested in the optimized build only (stage 10).
set -euo pipefail
BUILD_DIR=build-asan BUILD_TYPE=Release SANITIZE=ON CMAKE_ARGS="-DSONARMAP_BUILD_BENCHMARKS=OFF -DSONARMAP_BUILD_ROS=OFF" bash scripts/test.sh
