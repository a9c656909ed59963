#!/usr/bin/env bash
# Sets up, builds and runs the whole test suite (unit and integration) with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/build.sh
ctest --test-dir build --output-on-failure --parallel "$(nproc)" --timeout 600 "$@"
