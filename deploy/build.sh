#!/usr/bin/env bash
# Installs what is missing (deploy/bootstrap.sh), then configures and builds into build/.
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/bootstrap.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build --parallel "$(nproc)"
