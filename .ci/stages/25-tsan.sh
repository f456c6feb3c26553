#!/usr/bin/env bash
# ThreadSanitizer: only the core, the engine and its concurrency tests (scripts/tsan.sh: the Mapper's
# stress test, runMapping with its callbacks, the ROS node's Mapper + ESDF + planner facade).
# Measured on the shared 2-core machine under load ~18: 5 min build, 1 s test (no warm cache for TSan).
set -euo pipefail
bash scripts/tsan.sh
