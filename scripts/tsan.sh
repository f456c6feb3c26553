#!/usr/bin/env bash
# ThreadSanitizer run of the streaming engine: builds only the core, the engine and its concurrency
# tests (sonarmap_engine_stress: tests/mapper_stress_test.cpp, tests/mapping_run_stress_test.cpp for
# engine/mapping_run.cpp, tests/node_facade_test.cpp for the ROS node's Mapper + ESDF + planner, which
# needs no ROS, tests/esdf_parallel_test.cpp for the ESDF's parallel batch rebuild) with
# -fsanitize=thread, then runs them; any reported race fails. No suppressions: in this build the core's
# parallel loops run on std::threads, which TSan sees (src/sonarmap/parallel/parallel_for.h), not on
# Debian's uninstrumented TBB. First, a deliberate race between two parts of one loop
# (tests/tsan/loop_race_canary.cpp) must be reported, or the run fails: proof that races there are seen.
# Environment: BUILD_DIR (build-tsan), JOBS, TSAN_REPEAT (3: runs of the test, each a new interleaving).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${BUILD_DIR:-build-tsan}"
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSONARMAP_TSAN=ON \
      -DSONARMAP_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$BUILD_DIR" --target sonarmap_engine_stress sonarmap_tsan_canary -j "${JOBS:-$(nproc)}"

canary_log="$(mktemp)"
trap 'rm -f "$canary_log"' EXIT
if TSAN_OPTIONS="halt_on_error=0 exitcode=66" "$BUILD_DIR/tests/sonarmap_tsan_canary" >"$canary_log" 2>&1; then
  cat "$canary_log"; echo "FAIL: ThreadSanitizer did not report the canary's deliberate race (tests/tsan/loop_race_canary.cpp)"; exit 1
fi
grep -q "WARNING: ThreadSanitizer: data race" "$canary_log" && grep -q "loop_race_canary.cpp" "$canary_log" || {
  cat "$canary_log"; echo "FAIL: the canary failed without ThreadSanitizer's report of its race"; exit 1; }
echo "canary: ThreadSanitizer reported the deliberate race between two parts of a parallel loop (as it must)"

# halt_on_error: the first race fails the run. history_size=7: the longest access history, so that an
# earlier write on another thread keeps its stack in a report.
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 history_size=7 ${TSAN_OPTIONS:-}"
"$BUILD_DIR/tests/sonarmap_engine_stress" --gtest_repeat="${TSAN_REPEAT:-3}" --gtest_brief=1
