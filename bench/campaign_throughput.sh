#!/usr/bin/env bash
# Campaign throughput: simulated vehicle-seconds per wall second of
# rotorguard-campaign for a number of vehicles per plant process, two
# plant+controller pairs at once (one per core here), recorder and injector
# included, start-up and the recorder's final commit included.
#   bench/campaign_throughput.sh [VEHICLES_PER_PLANT...]   (default: 1 16 64)
# Env: BUILD (default build), DURATION (simulated s per flight, default 60),
#      JOBS (pairs at once, default 2), DOMAIN (DDS domain, default 90).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
bin="${BUILD:-$here/build}/bin"
duration="${DURATION:-60}"
jobs="${JOBS:-2}"
domain="${DOMAIN:-90}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(1 16 64)

printf '| vehicles per plant | flights | simulated vehicle-s | wall s | vehicle-s per wall s | plant real-time factor |\n'
printf '|---|---|---|---|---|---|\n'
for v in "${sizes[@]}"; do
  flights=$((v * jobs))
  cat > "$work/spec-$v.yaml" <<SPEC
name: throughput-$v
flights: $flights
duration: $duration
start_altitude: 10.0
labels: {hover: 1, stabilize: 1, abrupt: 1, destabilize: 1, loss_signal: 0, failure: 0}
fault: {onset: [10.0, 40.0], severity: {abrupt: [0.15, 0.3]}}
wind: {speed: [0.0, 5.0], turbulence_w20: [0.0, 5.0]}
mission: {kinds: {hover: 1, random: 1}, speed: [1.0, 3.0]}
SPEC
  start=$(date +%s.%N)
  "$bin/rotorguard-campaign" --preset "$work/spec-$v.yaml" --seed 1 --out "$work/rec-$v.sqlite" --jobs "$jobs" \
    --vehicles-per-plant "$v" --domain "$domain" --no-progress --work-dir "$work/w-$v" \
    --service-log-level info > "$work/out-$v.txt" 2>&1 || { cat "$work/out-$v.txt"; exit 1; }
  end=$(date +%s.%N)
  sim=$(sqlite3 "$work/rec-$v.sqlite" 'SELECT sum(end_time) FROM flights')
  rt=$(grep -h 'x real time' "$work"/w-$v/plant-*.log | sed -E 's/.*\(([0-9.]+)x real time.*/\1/' | paste -sd/ -)
  awk -v v="$v" -v f="$flights" -v s="$sim" -v a="$start" -v b="$end" -v rt="$rt" \
    'BEGIN { w = b - a; printf "| %d | %d | %.0f | %.1f | %.1f | %s |\n", v, f, s, w, s / w, rt }'
  rm -f "$work/rec-$v.sqlite"*
done
