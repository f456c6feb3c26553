#!/usr/bin/env bash
# ThreadSanitizer run of the streaming engine: builds only the core, the engine and its concurrency
# tests (sonarmap_engine_stress: tests/mapper_stress_test.cpp, tests/mapping_run_stress_test.cpp for
# engine/mapping_run.cpp, tests/node_facade_test.cpp for the ROS node's Mapper + ESDF + planner, which
# needs no ROS, tests/esdf_parallel_test.cpp for the ESDF's TBB-parallel batch rebuild) with
# -fsanitize=thread, then runs them; any reported race fails.
# Environment: BUILD_DIR (build-tsan), JOBS, TSAN_REPEAT (3: runs of the test, each a new interleaving).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${BUILD_DIR:-build-tsan}"
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSONARMAP_TSAN=ON \
      -DSONARMAP_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$BUILD_DIR" --target sonarmap_engine_stress -j "${JOBS:-$(nproc)}"
# halt_on_error: the first race fails the run; the suppressions name only uninstrumented libraries.
# history_size=7: the longest access history, so that a TBB worker's earlier write keeps its stack (with
# the default, ESDF rebuild()'s merge of its workers' results after parallel_for was reported against a
# worker write "failed to restore the stack", which the libtbb suppression cannot match).
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 history_size=7 suppressions=$PWD/scripts/tsan.supp ${TSAN_OPTIONS:-}"
# Races between two TBB tasks cannot be reported with that suppression (docs/engine.md, "Concurrency
# testing"): what this checks is the engine's own threads against each other and the map they share.
"$BUILD_DIR/tests/sonarmap_engine_stress" --gtest_repeat="${TSAN_REPEAT:-3}" --gtest_brief=1
