#!/usr/bin/env bash
# Sets up, builds and runs the main job:
#  1. a real-time flight of plant and controller as separate processes over
#     Fast DDS, printing what the vehicle does (Ctrl-C ends it early);
#  2. the paper's data set made for real: 100 labelled flights in lockstep
#     through the fault injector, plants, controllers and the recorder into one
#     SQLite recording, exported as WEKA ARFF with the paper's columns.
# Output goes to output/<date-time>/ (override with ROTORGUARD_DEMO_OUT).
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/build.sh
./build/bin/rotorguard-launch config/launch/demo.yaml "$@"
out="${ROTORGUARD_DEMO_OUT:-output/$(date +%Y%m%d-%H%M%S)}"
mkdir -p "$out"
echo "== the paper's data set: rotorguard-campaign --preset paper -> $out/paper.sqlite"
./build/bin/rotorguard-campaign --preset paper --seed 1 --out "$out/paper.sqlite"
./build/bin/rotorguard-export --in "$out/paper.sqlite" --format arff --schema paper --out "$out/paper.arff"
echo "== done: $out/paper.sqlite (SQLite recording), $out/paper.arff (WEKA)"
