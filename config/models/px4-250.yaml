# The PX4 model: the default preset's causal TCN for PX4's sensor_combined at
# 250 Hz (config/imu/px4.yaml: 1 kHz raw samples averaged over 4 ms, no
# low-pass), trained on the px4 campaign (the default campaign's flights
# through that pipeline). rotorguard-inference --source px4 picks its model,
# config/models/px4-250.rgm, for a 250 Hz stream:
#   rotorguard-campaign --preset px4 --seed 1 --out px4.sqlite
#   rotorguard-train --data px4.sqlite --preset px4-250 --out config/models/px4-250.rgm
# The default network at half the rate: the same full-rate front end (kernel
# 7, dilations 1-8: 35 samples, 140 ms), the same 1.2 s of context after a
# pooling of 4 (dilations 1-16 instead of 1-32: receptive field 314 samples,
# 1.26 s), and windows as dense in time (every 128 ms, every 16 ms in the
# 500 ms after an onset). Three networks (seeds 1, 3 and 5), each trained
# alone (seed 1 in 39 min on a loaded 2-core VM, seed 3 in 16 min on an idle
# one, seed 5 in 8.3 min) and joined with
#   rotorguard-train --combine seed1.rgm seed3.rgm seed5.rgm --out config/models/px4-250.rgm
# which is what `--preset px4-250` trains in one run.
# The decision rule: a fault label needs more than half the probability
# (decision.min_fault_probability 0.5), a loss-of-signal label 0.7
# (min_fault_probability_for), else the window is hover. Chosen on the
# validation flights and on a nominal set of their own (px4-nominal, seed 7,
# 5.6 flight-hours): 0.5 took the false alarms before the onsets from 3.8 to
# 0.9 per hour and the 6-condition accuracy from 97.80% to 98.04%, for 5-7 ms
# more latency (failure median 16.6 -> 22.0 ms); on the nominal set the
# alarms were loss-of-signal calls on flights whose motors saturate (the
# paper's Table 2 gains, a heavy payload in wind), 15 with two networks, 12
# with three, 1 with three and loss_signal 0.7, which left the validation
# flights' figures as they were (98.10% over 6 conditions; loss-of-signal
# median 180 ms either way). Its figures on flights it never saw are in
# README's "The models for autopilot streams".
name: px4-250
description: causal TCN for PX4 sensor_combined at 250 Hz (316-sample window, 1.26 s); streams
classes: "21"
input: {window: 316, stride: 32, hover_stride: 32, onset_stride: 4, onset_span: 125, vibration_products: true}
split: {train: 0.7, validation: 0.15, seed: 1}
network:
  - {kind: conv1d, filters: 24, kernel: 7, dilation: 1}
  - {kind: relu}
  - {kind: conv1d, filters: 24, kernel: 3, dilation: 2}
  - {kind: relu}
  - {kind: conv1d, filters: 24, kernel: 3, dilation: 4}
  - {kind: relu}
  - {kind: conv1d, filters: 24, kernel: 3, dilation: 8}
  - {kind: relu}
  - {kind: avg_pool1d, size: 4}
  - {kind: conv1d, filters: 32, kernel: 3, dilation: 1}
  - {kind: relu}
  - {kind: conv1d, filters: 32, kernel: 3, dilation: 2}
  - {kind: relu}
  - {kind: conv1d, filters: 32, kernel: 3, dilation: 4}
  - {kind: relu}
  - {kind: conv1d, filters: 32, kernel: 3, dilation: 8}
  - {kind: relu}
  - {kind: conv1d, filters: 32, kernel: 3, dilation: 16}
  - {kind: relu}
  - {kind: avg_pool1d, size: 8, stride: 1}
  - {kind: last_step}
  - {kind: dense, units: 64}
  - {kind: relu}
  - {kind: dense}
training:
  optimizer: adam
  learning_rate: 0.002
  batch: 128
  epochs: 8
  patience: 0
  lr_decay: 0.6
  seeds: [1, 3, 5]
  threads: 2
  class_weights: none
decision:
  min_fault_probability: 0.5
  min_fault_probability_for: {loss_signal: 0.7}
