#!/usr/bin/env bash
# Source coverage the fuzz corpus reaches: builds the libFuzzer targets with clang's source-based
# coverage (-fprofile-instr-generate -fcoverage-mapping; the library without sanitizers, so it is a
# separate build, $BUILD_DIR = build-fuzz-cov), replays every input of each target's corpus once
# (the committed seeds plus what scripts/fuzz.sh found, build-fuzz/fuzz/work/<target>/; no fuzzing),
# and prints, per target, the line coverage of the source files of the parser it fuzzes.
# Environment: BUILD_DIR (build-fuzz-cov), FUZZ_WORK (build-fuzz/fuzz/work), JOBS (2). Results:
# docs/fuzzing.md.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${BUILD_DIR:-build-fuzz-cov}"
FUZZ_WORK="${FUZZ_WORK:-build-fuzz/fuzz/work}"
COV="-fprofile-instr-generate -fcoverage-mapping"
source scripts/lib/fuzz_build.sh
configure_fuzz_build "$BUILD_DIR" Release "$COV -fsanitize=fuzzer-no-link" "$COV"
cmake --build "$BUILD_DIR" --target fuzzers -j "${JOBS:-2}"

# target -> the parser's own sources (what "coverage reached" is about; yaml-cpp, OpenVDB and libpng
# are system libraries and not instrumented)
declare -A SOURCES=(
  [oculus]="src/sonarmap/io/oculus_reader.cpp"
  [aris]="src/sonarmap/io/aris_reader.cpp"
  [didson]="src/sonarmap/io/didson_reader.cpp"
  [png]="src/sonarmap/io/png_image.cpp"
  [dataset]="src/sonarmap/io/dataset.cpp src/sonarmap/io/csv.cpp src/sonarmap/io/sonar_yaml.cpp"
  [config]="src/sonarmap/io/config.cpp src/sonarmap/io/yaml_fields.cpp"
  [map_file]="src/sonarmap/io/map_file.cpp src/sonarmap/io/map_file_stream.cpp"
  [learned_model]="src/sonarmap/io/learned_model_file.cpp"
)
export ASAN_OPTIONS="detect_leaks=0" LSAN_OPTIONS="suppressions=$PWD/fuzz/lsan.supp" UBSAN_OPTIONS="suppressions=$PWD/fuzz/ubsan.supp"
out="$BUILD_DIR/coverage"
mkdir -p "$out"
printf '%-14s %8s  %s\n' target inputs "line coverage of the parser's sources (covered/lines)"
for t in $FUZZ_ALL_TARGETS; do
  # The work folder first: libFuzzer would write new inputs into the first folder (with -runs=0 it
  # writes none), and the committed corpus must never change.
  dirs=()
  [ -d "$FUZZ_WORK/$t" ] && dirs+=("$FUZZ_WORK/$t")
  dirs+=("fuzz/corpus/$t")
  inputs=$(find "${dirs[@]}" -type f | wc -l)
  rm -f "$out/$t".*.profraw
  LLVM_PROFILE_FILE="$out/$t.%p.profraw" "$BUILD_DIR/fuzz/${t}_fuzz" -runs=0 "${dirs[@]}" >"$out/$t.log" 2>&1
  llvm-profdata merge -sparse "$out/$t".*.profraw -o "$out/$t.profdata"
  objects=()
  for lib in "$BUILD_DIR"/src/libsonarmap_*.so; do objects+=(-object "$lib"); done
  summary="$(llvm-cov report "$BUILD_DIR/fuzz/${t}_fuzz" "${objects[@]}" -instr-profile="$out/$t.profdata" 2>/dev/null |
    awk -v files="${SOURCES[$t]}" '
      BEGIN { n = split(files, f, " "); for (i = 1; i <= n; ++i) want[f[i]] = 1 }
      ($1 in want) { k = split($1, p, "/"); printf "%s %d/%d lines (%s), ", p[k], $8 - $9, $8, $10 }')"
  printf '%-14s %8s  %s\n' "$t" "$inputs" "${summary%, }"
done
