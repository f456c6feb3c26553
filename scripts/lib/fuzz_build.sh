# Shared by scripts/fuzz.sh and scripts/fuzz_coverage.sh (sourced, not run): the fuzz targets and the
# one cmake configuration of a libFuzzer build, so the two cannot drift apart.
FUZZ_ALL_TARGETS="oculus aris didson png dataset config map_file learned_model"

# configure_fuzz_build BUILD_DIR BUILD_TYPE CXX_FLAGS LINKER_FLAGS: clang, fuzzers only (no tests, no
# benchmarks), SONARMAP_BUILD_FUZZERS=ON (which also defines SONARMAP_FUZZING: checksums skipped).
configure_fuzz_build() {
  CXX=clang++ cmake -S . -B "$1" -G Ninja -DCMAKE_BUILD_TYPE="$2" -DSONARMAP_BUILD_FUZZERS=ON \
    -DSONARMAP_BUILD_TESTS=OFF -DSONARMAP_BUILD_BENCHMARKS=OFF -DCMAKE_CXX_FLAGS="$3" \
    -DCMAKE_EXE_LINKER_FLAGS="$4" -DCMAKE_SHARED_LINKER_FLAGS="$4" >/dev/null
}
