#!/usr/bin/env bash
# The command line's output rules (issue 13 §6): progress bars only on a terminal, never in a pipe;
# -q silences them; -v gives one line per mapped frame; usage errors exit 2, errors 1; the global
# help documents the exit codes. The terminal is a real pseudo-terminal from script(1).
# $1 = sonarmap binary, $2 = source dir, $3 = build dir.
set -euo pipefail
SONARMAP="$1"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
expect_exit() {  # expect_exit CODE cmd...
  local want="$1"; shift
  set +e; "$@" >"$WORK/out.txt" 2>"$WORK/err.txt"; local got=$?; set -e
  [ "$got" = "$want" ] || { cat "$WORK/err.txt" >&2; fail "exit $got, expected $want: $*"; }
}

"$SONARMAP" simulate lakebed -o "$WORK/ds" --frames 3 2>"$WORK/sim_err.txt" >/dev/null
[ ! -s "$WORK/sim_err.txt" ] || fail "simulate drew on stderr in a pipe: $(cat "$WORK/sim_err.txt")"

# In a pipe: no bar.
"$SONARMAP" map "$WORK/ds" -o "$WORK/m1" >/dev/null 2>"$WORK/map_err.txt"
[ ! -s "$WORK/map_err.txt" ] || fail "map drew on stderr in a pipe"

# On a terminal: the bar, ending at 3/3 frames.
if command -v script >/dev/null; then
  script -qec "'$SONARMAP' map '$WORK/ds' -o '$WORK/m2'" /dev/null >"$WORK/tty.txt"
  grep -q "map \[#*\] 3/3 frames" "$WORK/tty.txt" || { cat -A "$WORK/tty.txt" >&2; fail "no progress bar on a terminal"; }
  script -qec "'$SONARMAP' -q map '$WORK/ds' -o '$WORK/m3'" /dev/null >"$WORK/tty_q.txt"
  ! grep -q "frames  " "$WORK/tty_q.txt" || fail "sonarmap -q map drew a bar"
  script -qec "'$SONARMAP' map '$WORK/ds' -o '$WORK/m3' --quiet" /dev/null >"$WORK/tty_q2.txt"
  ! grep -q "frames  " "$WORK/tty_q2.txt" || fail "map --quiet drew a bar"
else
  echo "note: script(1) not found; the terminal half is not checked"
fi

# evaluate: a bar per pass on a terminal, silent in a pipe.
"$SONARMAP" evaluate "$WORK/m1" --ground-truth "$WORK/ds" >/dev/null 2>"$WORK/eval_err.txt"
[ ! -s "$WORK/eval_err.txt" ] || fail "evaluate drew on stderr in a pipe: $(head -c 300 "$WORK/eval_err.txt")"
if command -v script >/dev/null; then
  script -qec "'$SONARMAP' evaluate '$WORK/m1' --ground-truth '$WORK/ds'" /dev/null >"$WORK/tty_eval.txt"
  grep -aq "evaluate, pass 1 \[#*\] [0-9]*/[0-9]* voxels" "$WORK/tty_eval.txt" || { cat -A "$WORK/tty_eval.txt" | head -5 >&2; fail "no evaluate bar"; }
fi

# -v: one line per frame, with its stage times.
"$SONARMAP" -v map "$WORK/ds" -o "$WORK/m4" >/dev/null 2>"$WORK/verbose.txt"
[ "$(grep -c '^frame [0-9]* oculus t=.* returns, .* voxels; read .* ms, tensor .* ms, update .* ms$' "$WORK/verbose.txt")" = 3 ] \
  || { cat "$WORK/verbose.txt" >&2; fail "-v did not print one line per frame"; }
cmp -s "$WORK/m1/occupied.ply" "$WORK/m4/occupied.ply" || fail "-v changed the map"  # (map.vdb holds a per-file UUID)

# Exit codes: usage errors 2, errors 1, help 0.
expect_exit 2 "$SONARMAP" map
expect_exit 2 "$SONARMAP" map "$WORK/ds" -o "$WORK/m5" --no-such-option
expect_exit 2 "$SONARMAP" -q -v map "$WORK/ds" -o "$WORK/m5"
grep -q "exclude each other" "$WORK/err.txt" || fail "no message for -q -v"
expect_exit 2 "$SONARMAP"
expect_exit 1 "$SONARMAP" map "$WORK/no-such-dataset" -o "$WORK/m6"
grep -q "no-such-dataset" "$WORK/err.txt" || fail "the error does not name the dataset"
expect_exit 0 "$SONARMAP" --help
grep -q "Exit codes: 0 success; 1 an error" "$WORK/out.txt" || fail "--help does not document the exit codes"
echo "ok"
