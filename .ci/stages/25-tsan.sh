#!/usr/bin/env bash
# ThreadSanitizer: only the core, the engine and the Mapper's stress test (tests/mapper_stress_test.cpp).
# Measured on the shared 2-core machine under load ~18: 5 min build, 1 s test (no warm cache for TSan).
set -euo pipefail
bash scripts/tsan.sh
