#!/usr/bin/env bash
# Sets up, builds and runs the main job: a real-time flight of plant and controller
# as separate processes over Fast DDS, printing what the vehicle does.
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/build.sh
exec ./build/bin/rotorguard-launch config/launch/demo.yaml "$@"
