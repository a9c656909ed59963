#!/usr/bin/env bash
# Sets up, builds and runs the main job: the live system in real time
# (config/demo.yaml: plant, controller, fault injector, recorder, inference and
# the monitor as separate processes over Fast DDS). Six vehicles fly; five get
# a fault each, every condition on another rotor; the monitor shows each fault
# being caught, then a summary. Then rotorguard-eval scores the same model
# offline on the same recording and writes its HTML report.
# Output goes to output/demo-<date-time>/ (override with ROTORGUARD_RUN_DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/build.sh
export ROTORGUARD_RUN_DIR="${ROTORGUARD_RUN_DIR:-output/demo-$(date +%Y%m%d-%H%M%S)}"
./build/bin/rotorguard-launch config/demo.yaml "$@"
dir="$ROTORGUARD_RUN_DIR"
echo "== offline evaluation of the same recording: rotorguard-eval -> $dir/report"
./build/bin/rotorguard-eval --model config/models/family-commands-3.rgm --data "$dir/demo.sqlite" --flights all --stride 1 \
  --report "$dir/report" --log-level warn
echo "== done"
echo "   live summary:   $dir/monitor.json (rotorguard-monitor)"
echo "   recording:      $dir/demo.sqlite (SQLite: IMU, truth, states, commands, live detections)"
echo "   report:         $dir/report/index.html"
echo "   service logs:   $dir/*.log"
