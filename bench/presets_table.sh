#!/bin/sh
# The presets side by side on one recording's held-out test flights: trains
# default, pooled, paper and paper_rows (or takes models already trained),
# evaluates each with rotorguard-eval and prints one table (accuracy on 6
# conditions and 21 labels, median / p95 detection latency and missed faults per
# condition, false alarms per nominal flight-hour). Not a CI test: on the
# 880-flight default campaign and two cores the trainings take about 1.5 hours
# (default alone, two networks, about 30 min). "train s" is the training time of
# every network of a model.
#
#   bench/presets_table.sh REC.sqlite [OUTDIR]
#
# OUTDIR (default presets-<date>) keeps the models, logs and reports; a model
# already there is not trained again if it was trained on REC by that preset
# (its header's data path and preset name), else it is trained anew.
set -eu
rec=${1:?usage: bench/presets_table.sh REC.sqlite [OUTDIR]}
out=${2:-presets-$(date +%Y%m%d-%H%M%S)}
here=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out"
rec_abs=$(cd "$(dirname "$rec")" && pwd)/$(basename "$rec")
trained_here() {  # MODEL PRESET: the model exists and was trained on REC by PRESET
  [ -f "$1" ] && /usr/bin/python3 - "$1" "$2" "$rec_abs" <<'PY'
import json, struct, sys
with open(sys.argv[1], "rb") as f:
    f.read(12); n, = struct.unpack("<Q", f.read(8)); t = json.loads(f.read(n))["training"]
sys.exit(0 if t.get("preset") == sys.argv[2] and t.get("data") == sys.argv[3] else 1)
PY
}
for p in default pooled paper paper_rows; do
  if ! trained_here "$out/$p.rgm" "$p"; then
    echo "== training $p" >&2
    "$here/build/bin/rotorguard-train" --data "$rec" --preset "$p" --out "$out/$p.rgm" --no-progress \
      > "$out/train-$p.log" 2>&1
  fi
  echo "== evaluating $p" >&2
  "$here/build/bin/rotorguard-eval" --model "$out/$p.rgm" --data "$rec" --report "$out/report-$p" \
    > "$out/eval-$p.log" 2>&1
done
/usr/bin/python3 - "$out" <<'PY'
import json, struct, sys
out = sys.argv[1]
conds = ["stabilize", "abrupt", "destabilize", "loss signal", "failure"]
def ms(v):
    return "-" if v is None else f"{v:.0f}"
print("| preset | train s | acc 6 | acc 21 | " + " | ".join(f"{c} median/p95 ms (missed)" for c in conds) +
      " | false alarms per nominal h (pre-onset) |")
print("|" + "---|" * (5 + len(conds)))
for p in ["default", "pooled", "paper", "paper_rows"]:
    m = json.load(open(f"{out}/report-{p}/metrics.json"))
    with open(f"{out}/{p}.rgm", "rb") as f:
        f.read(12); n, = struct.unpack("<Q", f.read(8)); h = json.loads(f.read(n))
    lat = m["latency_ms"]
    cells = [f'{ms(lat[c]["median"])}/{ms(lat[c]["p95"])} ({lat[c]["missed"]}/{lat[c]["n"]})' for c in conds]
    fa = m["false_alarms_per_hour"]
    train_s = h["training"]["train_seconds"] + sum(mm["training"]["train_seconds"] for mm in h.get("members", []))
    print(f'| {p} | {train_s:.0f} | {m["accuracy_6"]:.4f} | {m["accuracy_21"]:.4f} | ' +
          " | ".join(cells) + f' | {fa["overall"]:.1f} ({fa["pre_onset"]["per_hour"]:.1f}) |')
PY
