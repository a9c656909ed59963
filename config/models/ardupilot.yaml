# The ArduPilot model: for AP_DDS's IMU topic (config/imu/ardupilot.yaml:
# 1 kHz, 20 Hz low-pass, the 400 Hz loop's newest sample every 6 ms:
# 166.7 Hz), trained on the ardupilot campaign:
#   rotorguard-campaign --preset ardupilot --seed 1 --out ardupilot.sqlite
#   rotorguard-train --data ardupilot.sqlite --preset ardupilot --out config/models/ardupilot.rgm
# The 20 Hz low-pass takes the motor lines out of the stream: what is left
# is the airframe's response. Front end kernel 5, dilations 1-4 (17 samples,
# 100 ms), a pooling of 2, dilations 1-16: receptive field 156 samples, 0.94 s.
name: ardupilot
description: causal TCN for ArduPilot AP_DDS IMU at 166.7 Hz (160-sample window, 0.96 s); streams
classes: "21"
input: {window: 160, stride: 21, hover_stride: 21, onset_stride: 3, onset_span: 83, vibration_products: true}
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
