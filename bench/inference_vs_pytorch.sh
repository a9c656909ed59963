#!/bin/sh
# The CNN's cost per IMU sample on one model, in one run: rotorguard's
# streaming pass (one new column per sample), its full-window pass, and
# PyTorch's full-window forward (Debian's python3-torch), all batch 1 on one
# thread. Not a CI test.
#
#   bench/inference_vs_pytorch.sh [MODEL.rgm] [SAMPLES]
#
# MODEL defaults to the shipped streaming model, config/models/default.rgm. Needs
# rotorguard-bench-stream (BUILD_DIR, default build/) and /usr/bin/python3 with
# torch (apt-get install python3-torch).
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
model=${1:-$here/config/models/default.rgm}
samples=${2:-200000}
build=${BUILD_DIR:-$here/build}
case $build in /*) ;; *) build=$here/$build ;; esac
bench=$build/bin/rotorguard-bench-stream
[ -f "$model" ] || { echo "$model: no such model file" >&2; exit 1; }
model=$(cd "$(dirname "$model")" && pwd)/$(basename "$model")  # python runs from bench/
[ -x "$bench" ] || { echo "$bench: not built (deploy/build.sh)" >&2; exit 1; }
/usr/bin/python3 -c "import torch" 2>/dev/null || { echo "/usr/bin/python3 has no torch: apt-get install python3-torch" >&2; exit 1; }

echo "== rotorguard ($bench)"
out=$("$bench" "$model" "$samples")
echo "$out"
echo "== pytorch"
py=$(cd "$here/bench" && /usr/bin/python3 torch_infer.py "$model" --threads 1)
echo "$py"
stream=$(echo "$out" | awk '/^streaming_us_per_sample/ {print $2}')
torch=$(echo "$py" | awk '/^pytorch_us_per_window/ {print $2}')
echo "== per IMU sample: streaming $stream us, pytorch $torch us: pytorch / streaming = $(awk "BEGIN {printf \"%.1f\", $torch / $stream}")"
