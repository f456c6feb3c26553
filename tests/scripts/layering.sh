#!/usr/bin/env bash
# The layering rules of docs/CONTRIBUTING-helpers.md and issue 11, checked on the sources:
#   1. Public headers (every src/sonarmap/**/*.h outside detail/: what `cmake --install` installs) take
#      text, paths and structs: no yaml-cpp or nlohmann include or type, and no include of a detail/
#      header (that would leak its parser types). Comments are ignored.
#   2. The core (geometry parallel image model map integrate esdf plan) includes only the core, Eigen, TBB and
#      the standard library.
#   3. The map needs nothing above it: map/ includes only map/ and geometry/ (not model/, for logit).
#   4. No TBB loop outside parallel/ (parallel/parallel_for.h says why).
# Every offender is listed with its file and line; exit 1 if there is any.
# $1 = sonarmap (unused), $2 = source dir.
set -euo pipefail
src="$2/src/sonarmap"
cd "$src"

# Headers allowed to expose a parser type for now (none: perf/bench_suite.h was the last, issue 11).
allow=()

fail=0
report() { echo "FAIL: $1" >&2; fail=1; }
# Lines of FILE without // comments, as "LINE:text".
code() { sed -e 's://.*$::' "$1" | grep -n . || true; }
allowed() { local f; for f in "${allow[@]}"; do [ "$1" = "$f" ] && return 0; done; return 1; }

# 1. Public headers.
checked=0
while IFS= read -r h; do
  h="${h#./}"
  checked=$((checked + 1))
  hits="$(code "$h" | grep -E '#[[:space:]]*include[[:space:]]*[<"](yaml-cpp|nlohmann)/|YAML::|nlohmann::|#[[:space:]]*include[[:space:]]*"sonarmap/.*/detail/' || true)"
  if allowed "$h"; then
    [ -n "$hits" ] || echo "note: $h is clean now: remove it from the allow-list in tests/scripts/layering.sh"
    continue
  fi
  while IFS= read -r line; do
    [ -n "$line" ] && report "public header src/sonarmap/$h:${line%%:*} exposes a parser type (move it to a .cpp or a detail/ header): ${line#*:}"
  done <<<"$hits"
done < <(find . -name '*.h' -not -path '*/detail/*' | sort)
[ "$checked" -gt 50 ] || report "only $checked public headers found under $src: wrong source dir?"

# 2. The core's includes.
for m in geometry parallel image model map integrate esdf plan; do
  for f in "$m"/*.h "$m"/*.cpp; do
    [ -e "$f" ] || continue
    while IFS= read -r line; do
      inc="$(sed -nE 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*([<"][^>"]*[>"]).*/\1/p' <<<"${line#*:}")"
      [ -n "$inc" ] || continue
      case "$inc" in
        \"sonarmap/geometry/* | \"sonarmap/parallel/* | \"sonarmap/image/* | \"sonarmap/model/* | \"sonarmap/map/* | \"sonarmap/integrate/* | \
        \"sonarmap/esdf/* | \"sonarmap/plan/*) ;;
        \<Eigen/* | \<tbb/* | \<oneapi/*) ;;
        \<immintrin.h\>) ;;  # the compiler's SIMD intrinsics (integrate/tensor_integrator_lanes.cpp), no library
        \<*/* | \<*.h\> | \"*) report "core file src/sonarmap/$f:${line%%:*} includes $inc (the core is Eigen + TBB only)" ;;
        *) ;;  # a standard header: <vector>, <cmath>, …
      esac
    done < <(code "$f")
  done
done

# 3. The map below the model.
for f in map/*.h map/*.cpp; do
  while IFS= read -r line; do
    inc="$(sed -nE 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"(sonarmap\/[^"]*)".*/\1/p' <<<"${line#*:}")"
    case "$inc" in
      "" | sonarmap/map/* | sonarmap/geometry/*) ;;
      *) report "src/sonarmap/$f:${line%%:*} includes $inc (the map uses only map/ and geometry/)" ;;
    esac
  done < <(code "$f")
done

# 4. Parallel loops only through parallel/ (its TSan build runs their parts on std::threads, which
#    ThreadSanitizer sees; a direct TBB loop would hide its races from scripts/tsan.sh: docs/engine.md).
while IFS= read -r f; do
  [ "${f%%/*}" = parallel ] && continue
  while IFS= read -r line; do
    case "${line#*:}" in
      *tbb::parallel_for\(* | *tbb::parallel_reduce\(* | *tbb::parallel_invoke\(* | *tbb::task_group*)
        report "src/sonarmap/$f:${line%%:*} calls TBB's loop directly (use parallel::parallelFor / parallelReduce)" ;;
    esac
  done < <(code "$f")
done < <(find . -name '*.h' -o -name '*.cpp' | sed 's|^\./||' | sort)

[ "$fail" -eq 0 ] || exit 1
echo "PASS: $checked public headers free of parser types (allow-listed for now: ${allow[*]}); core includes Eigen/TBB only; map uses only map/ and geometry/; parallel loops through parallel/ only"
