#!/usr/bin/env bash
# Runs every libFuzzer target of a ROTORGUARD_FUZZ build for a bounded time,
# two at a time, from the seed corpus kept in the repository (fuzz/corpus/<target>,
# read only: new inputs go to a temporary directory) and, for the flight-log
# readers, the small logs make_log_seeds builds, and prints, per target,
# the executions, their rate, the coverage reached (libFuzzer's cov: edges and
# ft: features) and the inputs it added. Any crash, sanitizer report, leak,
# timeout (10 s per input) or out-of-memory (2 GB) fails the run; the input
# that caused it is kept under $FUZZ_ARTIFACTS (default: build-san/fuzz/artifacts).
#   deploy/fuzz.sh [BUILD_DIR]      (FUZZ_SECONDS per target, default 60)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-san}
seconds=${FUZZ_SECONDS:-60}
artifacts=${FUZZ_ARTIFACTS:-$build/fuzz/artifacts}
mkdir -p "$artifacts"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# The flight-log readers' seeds are built logs (make_log_seeds), not kept in
# the repository.
"$build/fuzz/make_log_seeds" "$work/seeds"

run() {  # TARGET
  local t=$1
  local corpora=()
  mkdir -p "$work/$t"
  for c in "fuzz/corpus/$t" "$work/seeds/$t"; do [ -d "$c" ] && corpora+=("$c"); done
  if "$build/fuzz/$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
       -artifact_prefix="$artifacts/$t-" "$work/$t" "${corpora[@]}" >"$work/$t.log" 2>&1; then
    echo ok >"$work/$t.status"
  else
    echo failed >"$work/$t.status"
  fi
}

targets=(fuzz_config fuzz_scenario fuzz_model fuzz_samples fuzz_ulog fuzz_dataflash fuzz_import fuzz_chunk)
for ((i = 0; i < ${#targets[@]}; i += 2)); do
  run "${targets[i]}" &
  [ $((i + 1)) -lt ${#targets[@]} ] && run "${targets[i + 1]}" &
  wait
done

status=0
printf '%-14s %12s %10s %8s %8s %8s  %s\n' target executions "exec/s" cov ft added result
for t in "${targets[@]}"; do
  log=$work/$t.log
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo -)
  rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo -)
  added=$(grep -o 'stat::new_units_added: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo -)
  last=$(grep -E '^#[0-9]+' "$log" | tail -n 1)
  cov=$(grep -o 'cov: [0-9]*' <<<"$last" | grep -o '[0-9]*' || echo -)
  ft=$(grep -o 'ft: [0-9]*' <<<"$last" | grep -o '[0-9]*' || echo -)
  result=$(cat "$work/$t.status")
  printf '%-14s %12s %10s %8s %8s %8s  %s\n' "$t" "$execs" "$rate" "$cov" "$ft" "$added" "$result"
  if [ "$result" != ok ]; then
    status=1
    echo "---- $t: the end of its log" >&2
    tail -n 60 "$log" >&2
  fi
done
exit $status
