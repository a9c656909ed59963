#!/bin/sh
# Training time: rotorguard-train against PyTorch (Debian's python3-torch) on
# the same windows, architecture, batch, optimiser, class weights and epochs,
# both on the same threads, in one run. Not a CI test.
#
#   bench/train_vs_pytorch.sh REC.sqlite [PRESET] [EPOCHS] [THREADS]
#
# PRESET defaults to default (config/models/default.yaml), EPOCHS to 3,
# one network (an ensemble preset's members each cost the same),
# THREADS to 2. Needs rotorguard-train (BUILD_DIR, default build/) and
# /usr/bin/python3 with torch (apt-get install python3-torch). PyTorch picks
# its vector kernels (AVX2, AVX-512) at run time; rotorguard's CNN kernels are
# built for the build machine's (ROTORGUARD_CNN_NATIVE, on by default), so both
# use the same instruction set. A portable build (-DROTORGUARD_CNN_NATIVE=OFF)
# is measured by pointing BUILD_DIR at it.
# Prints both seconds per epoch and their ratio; the windows go to a temporary
# directory that is removed.
set -eu
rec=${1:?usage: bench/train_vs_pytorch.sh REC.sqlite [PRESET] [EPOCHS] [THREADS]}
preset=${2:-default}
epochs=${3:-3}
threads=${4:-2}
here=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$here/build}
case $build in /*) ;; *) build=$here/$build ;; esac
train=$build/bin/rotorguard-train
[ -x "$train" ] || { echo "$train: not built (deploy/build.sh)" >&2; exit 1; }
/usr/bin/python3 -c "import torch" 2>/dev/null || { echo "/usr/bin/python3 has no torch: apt-get install python3-torch" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM

echo "== rotorguard-train ($preset, $epochs epochs, $threads threads)"
"$train" --data "$rec" --preset "$preset" --epochs "$epochs" --patience 0 --threads "$threads" --members 1 \
  --out "$tmp/model.rgm" --dump-windows "$tmp/windows" 2>&1 | grep -E "^epoch|windows of|best epoch"
cpp=$(/usr/bin/python3 - "$tmp/model.rgm" <<'PY'
import json, struct, sys
with open(sys.argv[1], "rb") as f:
    f.read(12); n, = struct.unpack("<Q", f.read(8)); h = json.loads(f.read(n))
t = h["training"]
print(f'{t["train_seconds"] / t["epochs_run"]:.3f}')
PY
)
echo "== PyTorch"
/usr/bin/python3 "$here/bench/torch_train.py" "$tmp/model.rgm" "$tmp/windows" --epochs "$epochs" \
  --threads "$threads" > "$tmp/torch.log"
grep -v '^pytorch_seconds_per_epoch' "$tmp/torch.log"
py=$(sed -n 's/^pytorch_seconds_per_epoch //p' "$tmp/torch.log")
echo
echo "seconds per epoch: rotorguard $cpp, pytorch $py"
/usr/bin/python3 -c "print(f'pytorch / rotorguard = {float($py) / float($cpp):.2f}x')"
