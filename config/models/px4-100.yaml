# The PX4 model for the uXRCE-DDS client's stock 100 Hz rate limit
# (config/imu/px4-100.yaml: the 250 Hz sensor_combined samples forwarded every
# 10 ms, 8 and 12 ms apart; the network sees them as they come, one step per
# sample, as rotorguard-inference does), trained on the px4-100 campaign:
#   rotorguard-campaign --preset px4-100 --seed 1 --out px4-100.sqlite
#   rotorguard-train --data px4-100.sqlite --preset px4-100 --out config/models/px4-100.rgm
# A shorter front end (kernel 5, dilations 1-4: 17 samples, 170 ms), a pooling
# of 2, dilations 1-16: receptive field 156 samples, 1.6 s.
name: px4-100
description: causal TCN for PX4 sensor_combined at the 100 Hz uXRCE-DDS limit (160-sample window, 1.6 s); streams
classes: "21"
input: {window: 160, stride: 13, hover_stride: 13, onset_stride: 2, onset_span: 50, vibration_products: true}
split: {train: 0.7, validation: 0.15, seed: 1}
network:
  - {kind: conv1d, filters: 24, kernel: 5, dilation: 1}
  - {kind: relu}
  - {kind: conv1d, filters: 24, kernel: 3, dilation: 2}
  - {kind: relu}
  - {kind: conv1d, filters: 24, kernel: 3, dilation: 4}
  - {kind: relu}
  - {kind: avg_pool1d, size: 2}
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
  seeds: [1]
  threads: 2
  class_weights: none
