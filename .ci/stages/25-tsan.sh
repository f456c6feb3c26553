#!/usr/bin/env bash
# ThreadSanitizer: only the core, the engine and its concurrency tests (scripts/tsan.sh: the Mapper's
# stress test, runMapping with its callbacks, the ROS node's Mapper + ESDF + planner facade).
# Measured on the shared 2-core machine: 5 min 13 s build + one test run from an empty build-tsan;
# the 3 test runs 30 + 75 + 87 s under varying load (docs/engine.md, "Concurrency testing"). The
# separable batch ESDF made them 379 + 411 + 519 s (stage 1370 s) while TBB's hand-offs were invisible
# to TSan; since the core's loops run on std::threads under TSan (17 Dec): 4 min 35 s build from empty,
# `TSAN_REPEAT=3 bash scripts/tsan.sh` with the build up to date 104 s, every test, no suppressions.
set -euo pipefail
bash scripts/tsan.sh
