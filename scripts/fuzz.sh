#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan, SONARMAP_FUZZING: checksums and CRCs skipped)
# in build-fuzz and runs each for a bounded time, starting from its committed seed corpus
# fuzz/corpus/<target>/ (new inputs go to $BUILD_DIR/fuzz/work/<target>/, never into the repository).
# Prints one line per target: seconds, executions, coverage (libFuzzer's cov = edges, ft = features)
# and the result. Environment: FUZZ_TIME (seconds per target, 20), FUZZ_TARGETS (all), BUILD_DIR
# (build-fuzz), JOBS (2), FUZZ_SEED (libFuzzer's -seed; unset = a new random seed per run: with a
# seed, the same inputs are tried in the same order, so a finding can be reproduced). A crash is saved in $BUILD_DIR/fuzz/artifacts/ and fails the script.
# Reports in code that is not sonarmap's are suppressed only as fuzz/ubsan.supp and fuzz/lsan.supp list (with why).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${BUILD_DIR:-build-fuzz}"
FUZZ_TIME="${FUZZ_TIME:-20}"
source scripts/lib/fuzz_build.sh
TARGETS="${FUZZ_TARGETS:-$FUZZ_ALL_TARGETS}"
SAN="-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer"

configure_fuzz_build "$BUILD_DIR" RelWithDebInfo "$SAN" "-fsanitize=address,undefined"
build_targets=()
for t in $TARGETS; do build_targets+=("${t}_fuzz"); done
cmake --build "$BUILD_DIR" --target "${build_targets[@]}" -j "${JOBS:-2}"

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$PWD/fuzz/lsan.supp}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1:suppressions=$PWD/fuzz/ubsan.supp}"
status=0
summary=()
fuzz_start=$SECONDS
for t in $TARGETS; do
  seeds="fuzz/corpus/$t"
  [ -d "$seeds" ] || { echo "error: no seed corpus $seeds"; exit 1; }
  work="$BUILD_DIR/fuzz/work/$t"
  log="$BUILD_DIR/fuzz/$t.log"
  mkdir -p "$work" "$BUILD_DIR/fuzz/artifacts"
  echo "== ${t}_fuzz for ${FUZZ_TIME}s ($(ls "$seeds" | wc -l) seeds${FUZZ_SEED:+, -seed=$FUZZ_SEED})"
  rc=0
  t0=$SECONDS
  seed_arg=()
  [ -n "${FUZZ_SEED:-}" ] && seed_arg=(-seed="$FUZZ_SEED")
  "$BUILD_DIR/fuzz/${t}_fuzz" "${seed_arg[@]}" -max_total_time="$FUZZ_TIME" -rss_limit_mb=2048 -timeout=20 -print_final_stats=1 \
    -artifact_prefix="$BUILD_DIR/fuzz/artifacts/${t}-" "$work" "$seeds" >"$log" 2>&1 || rc=$?
  runs="$(grep -oE 'stat::number_of_executed_units: *[0-9]+' "$log" | grep -oE '[0-9]+$' || echo '?')"
  cov="$(grep -oE 'cov: [0-9]+ ft: [0-9]+' "$log" | tail -1 || true)"
  if [ "$rc" -eq 0 ]; then result="no findings"; else result="FINDING (exit $rc), see $log"; status=1; tail -n 40 "$log"; fi
  summary+=("$(printf '%-14s %4ss %10s runs  %-22s %s' "$t" "$((SECONDS - t0))" "$runs" "${cov:-cov: ?}" "$result")")
done
echo "== fuzz summary (seconds are wall time, runs = inputs executed, cov = edges reached)"
printf '%s\n' "${summary[@]}"
echo "total: $((SECONDS - fuzz_start)) s of fuzzing, $(wc -w <<<"$TARGETS") targets"
exit $status
