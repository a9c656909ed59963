#!/usr/bin/env bash
# Sets up, builds and runs the whole test suite (unit and integration) with
# ctest; first the inference ring's two-thread stress test built with
# ThreadSanitizer in its own tree (build-tsan/, only that target: seconds).
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/build.sh
cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DROTORGUARD_SANITIZE=thread \
  -DROTORGUARD_BUILD_BENCH=OFF >/dev/null
cmake --build build-tsan --target inference_ring_test
echo "== ThreadSanitizer: build-tsan/tests/inference_ring_test"
TSAN_OPTIONS="halt_on_error=1 exitcode=66" ./build-tsan/tests/inference_ring_test
ctest --test-dir build --output-on-failure --parallel "$(nproc)" --timeout 600 "$@"
