#!/usr/bin/env bash
# The README's test command, exactly as a user runs it: optimized build, every test (scenario-sized
# ones included). Measured times: docs/ci.md.
set -euo pipefail
bash scripts/test.sh
