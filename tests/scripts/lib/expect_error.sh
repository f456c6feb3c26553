# Sourced by the CLI shell tests (not a test itself: tests/scripts/lib/ is not globbed). Needs $WORK
# and a fail() of the test's own.
# expect_error "substring" cmd…: the command exits non-zero and its stderr contains the substring
# (every bad input gets a clear message, docs/bad_input.md).
expect_error() {
  local want="$1"; shift
  if "$@" >"$WORK/out.txt" 2>"$WORK/err.txt"; then fail "succeeded: $*"; fi
  grep -qF -- "$want" "$WORK/err.txt" || { cat "$WORK/err.txt" >&2; fail "message lacks '$want': $*"; }
}
