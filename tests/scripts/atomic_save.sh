#!/usr/bin/env bash
# No data lost: `sonarmap export --format vdb` rewrites a map file while it is killed with SIGKILL
# at random moments. After every kill the target must be either byte-identical to the previous map
# or a complete new map (its checksums verify), never a partial file. The test counts the kills
# that landed inside a save (a temporary file was left behind) and fails unless there were several,
# so it cannot pass without having tested anything.
# $1 = sonarmap binary, $2 = source dir, $3 = build dir.
set -euo pipefail
BIN="$1"; BUILD="$3"
WORK="$(mktemp -d "$BUILD/atomic_save.XXXXXX")"
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# A map of some 10^5 voxels (a few MB), so that one save takes long enough to be hit.
"$BIN" simulate lakebed -o "$WORK/ds" --frames 2 --seed 3 -q >/dev/null
"$BIN" map "$WORK/ds" -o "$WORK/m" -q --no-voxels-csv >/dev/null
PREVIOUS="$WORK/m/map.vdb"
TARGET="$WORK/target/map.vdb"
mkdir -p "$WORK/target"
"$BIN" info "$PREVIOUS" > "$WORK/info_previous.txt"

now_ms() { date +%s%3N; }
t0=$(now_ms)
cp "$PREVIOUS" "$TARGET"
"$BIN" export "$PREVIOUS" --format vdb -o "$TARGET" >/dev/null
full_ms=$(( $(now_ms) - t0 ))
echo "one uninterrupted export: ${full_ms} ms, $(stat -c %s "$TARGET") bytes"

mid_save=0 intact=0 replaced=0 attempts=0
start=$SECONDS  # at most 80 kills and 400 s (sanitizer builds are ~10x slower): then judge what was seen
while [ "$attempts" -lt 80 ] && [ "$mid_save" -lt 5 ] && [ $((SECONDS - start)) -lt 400 ]; do
  attempts=$((attempts + 1))
  cp "$PREVIOUS" "$TARGET"
  delay_ms=$(( RANDOM % (full_ms + 1) ))
  "$BIN" export "$PREVIOUS" --format vdb -o "$TARGET" >/dev/null 2>&1 &
  pid=$!
  sleep "$(awk -v ms="$delay_ms" 'BEGIN { printf "%.3f", ms / 1000 }')"
  kill -KILL "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  temporaries=("$WORK"/target/map.vdb.tmp-*)
  if [ -e "${temporaries[0]}" ]; then
    mid_save=$((mid_save + 1))
    rm -f "${temporaries[@]}"
  fi
  if cmp -s "$TARGET" "$PREVIOUS"; then
    intact=$((intact + 1))
  else
    "$BIN" info "$TARGET" > "$WORK/info_target.txt" 2>&1 || { cat "$WORK/info_target.txt"; fail "attempt $attempts (kill after ${delay_ms} ms): the target is neither the previous map nor a complete map"; }
    replaced=$((replaced + 1))
  fi
done
echo "$attempts kills: $mid_save inside a save, target intact $intact times, completely replaced $replaced times"
[ "$mid_save" -ge 3 ] || fail "only $mid_save of $attempts kills landed inside a save: the test did not test"
echo "atomic_save: OK"
