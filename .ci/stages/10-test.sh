#!/usr/bin/env bash
# The README's test command, exactly as a user runs it: optimized build, every test (scenario-sized
# ones included). Cold: see docs/ci.md.
set -euo pipefail
bash scripts/test.sh
