#!/usr/bin/env bash
# Sets up, builds and runs the whole test suite (unit and integration) with
# ctest, then the sanitizer and fuzzing runs, each in its own tree:
#  - build-san/ (clang): every unit test (ctest label `unit`) with
#    AddressSanitizer and UndefinedBehaviorSanitizer (any report fails), and
#    the libFuzzer targets (fuzz/), each run for FUZZ_SECONDS (default 10
#    here, a regression run over the corpus; deploy/fuzz.sh alone: 60) from
#    the corpus in fuzz/corpus (deploy/fuzz.sh);
#  - build-tsan/ (gcc): the threaded code with ThreadSanitizer: the inference
#    ring's two-thread stress test, the controller's alarm board (a reader
#    beside a writer), and the CNN trainer's worker threads.
# Each phase ends with the seconds it took ("-- build: 812 s").
# Extra arguments go to the first ctest run.
set -euo pipefail
cd "$(dirname "$0")/.."
phase_start=$SECONDS
took() {  # PHASE
  echo "-- $1: $((SECONDS - phase_start)) s"
  phase_start=$SECONDS
}
./deploy/build.sh
took "set-up and build (build/)"
ctest --test-dir build --output-on-failure --parallel "$(nproc)" --timeout 600 "$@"
took "test suite"

configure() {  # DIR CMAKE_ARGS...
  local dir=$1
  shift
  # Line tables only (-g1): the sanitizers' reports still name file and
  # line, and both trees build faster than with full debug information.
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" \
    -DROTORGUARD_BUILD_BENCH=OFF "$@" >/dev/null
}

echo "== AddressSanitizer + UndefinedBehaviorSanitizer: the unit tests (build-san/)"
CC=clang CXX=clang++ configure build-san -DROTORGUARD_SANITIZE=address,undefined -DROTORGUARD_FUZZ=ON
cmake --build build-san --parallel "$(nproc)" --target unit_tests fuzzers
took "sanitizer build (build-san/)"
ASAN_OPTIONS="detect_leaks=1" UBSAN_OPTIONS="print_stacktrace=1" \
  ctest --test-dir build-san -L unit --output-on-failure --parallel "$(nproc)" --timeout 900
took "unit tests under ASan and UBSan"

echo "== libFuzzer: the YAML, scenario, model and sample decoders, the flight-log readers, the recording chunk decoder (build-san/fuzz/)"
FUZZ_SECONDS=${FUZZ_SECONDS:-10} ./deploy/fuzz.sh build-san
took "fuzzing"

echo "== ThreadSanitizer: the ring, the alarm board and the trainer's threads (build-tsan/)"
configure build-tsan -DROTORGUARD_SANITIZE=thread
cmake --build build-tsan --parallel "$(nproc)" --target inference_ring_test controller_alarm_board_test cnn_test
took "ThreadSanitizer build (build-tsan/)"
export TSAN_OPTIONS="halt_on_error=1 exitcode=66"
./build-tsan/tests/inference_ring_test
./build-tsan/tests/controller_alarm_board_test
./build-tsan/tests/cnn_test --gtest_filter='Reproducibility.*:Trainer.*:Learning.*'
took "threaded tests under TSan"
echo "-- whole run: $SECONDS s"
