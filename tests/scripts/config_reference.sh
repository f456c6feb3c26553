#!/usr/bin/env bash
# docs/configuration.md and the config fuzzer's defaults seed are exactly what
# scripts/config_reference.sh generates from the code's defaults.
# $1 = sonarmap binary, $2 = source dir, $3 = build dir.
set -euo pipefail
SONARMAP="$1"; SRC="$2"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
mkdir -p "$WORK/repo/scripts" "$WORK/repo/docs"
cp "$SRC/scripts/config_reference.sh" "$WORK/repo/scripts/"
bash "$WORK/repo/scripts/config_reference.sh" "$SONARMAP"
if ! diff -u "$SRC/docs/configuration.md" "$WORK/repo/docs/configuration.md"; then
  echo "FAIL: docs/configuration.md is out of date: run  bash scripts/config_reference.sh" >&2
  exit 1
fi
if ! diff -u "$SRC/fuzz/corpus/config/defaults.yaml" "$WORK/repo/fuzz/corpus/config/defaults.yaml"; then
  echo "FAIL: fuzz/corpus/config/defaults.yaml is out of date: run  bash scripts/config_reference.sh" >&2
  exit 1
fi
