# The family preset (family.yaml: the same network, heads and optimisation)
# with the motor commands as four more input channels (u1..u4, after the IMU
# and the vibration products): how hard each rotor is driven, which makes a
# weak rotor's loss of thrust visible in steady flight. rotorguard-inference
# takes them live from rotorguard/motor_command, or PX4's actuator_motors
# with --source px4 (README's "Motor commands as input").
# config/models/family-commands.rgm is this preset trained on the same
# 3,520-flight campaign as family.rgm:
#   rotorguard-campaign --preset family-double --flights 3520 --seed 11 --vehicles-per-plant 880 --out double3520.sqlite
#   rotorguard-train --data double3520.sqlite --preset family-commands --out config/models/family-commands.rgm
# (53 min beside other work on 2 cores, early stop after epoch 6, best epoch
# 4, validation accuracy 0.906, 7.7 GB resident). Its figures are in
# README's "Each rotor's state".
# The effectiveness term is weighted 4: its binary cross-entropy against a
# soft target is small beside the classes' cross-entropy (a 0.05 error at
# e = 0.8, estimated 0.75, costs 0.007 before the weight).
name: family-commands
description: causal TCN on the IMU and the motor commands with per-rotor condition and effectiveness heads, for vehicles of any size
classes: "21"
input: {window: 572, stride: 64, hover_stride: 64, onset_stride: 8, onset_span: 250, vibration_products: true, motor_commands: true}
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
  - {kind: conv1d, filters: 32, kernel: 3, dilation: 32}
  - {kind: relu}
  - {kind: avg_pool1d, size: 8, stride: 1}
  - {kind: last_step}
  - {kind: dense, units: 64}
  - {kind: relu}
  - {kind: dense}
heads: {rotors: true, condition_weight: 1.0, effectiveness_weight: 4.0}
training:
  optimizer: adam
  learning_rate: 0.002
  batch: 128
  epochs: 8
  patience: 2
  lr_decay: 0.6
  seeds: [1]
  threads: 2
  class_weights: none
