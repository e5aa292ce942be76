#!/usr/bin/env bash
# test.sh: set up, build with AddressSanitizer + UndefinedBehaviorSanitizer, run every test.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
scripts/setup.sh
cmake --preset asan >/dev/null
cmake --build --preset asan
ctest --preset asan -j "$(nproc)"
