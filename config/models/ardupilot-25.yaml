# A causal TCN for ArduPilot's logged 25 Hz IMU (config/imu/ardupilot-25.yaml):
# a 2 s window, receptive field 63 samples (2.5 s). An experiment, not a
# shipped model: trained on config/campaigns/ardupilot-25.yaml (seed 1) it
# scores 74.5% over 6 conditions on its test split and finds no damaged
# propeller (README, "The models for autopilot streams").
name: ardupilot-25
description: causal TCN for ArduPilot's 25 Hz IMU log (50-sample window, 2 s)
classes: "21"
input: {window: 50, stride: 3, hover_stride: 3, onset_stride: 1, onset_span: 13, vibration_products: true}
split: {train: 0.7, validation: 0.15, seed: 1}
network:
  - {kind: conv1d, filters: 24, kernel: 3, dilation: 1}
  - {kind: relu}
  - {kind: conv1d, filters: 24, kernel: 3, dilation: 2}
  - {kind: relu}
  - {kind: conv1d, filters: 32, kernel: 3, dilation: 4}
  - {kind: relu}
  - {kind: conv1d, filters: 32, kernel: 3, dilation: 8}
  - {kind: relu}
  - {kind: conv1d, filters: 32, kernel: 3, dilation: 16}
  - {kind: relu}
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
