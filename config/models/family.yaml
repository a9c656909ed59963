# The default network (default.yaml: the same input, layers and optimisation)
# with per-rotor heads (common/cnn/heads.hpp), trained on vehicles of every
# size and on two faults at once: each detection then says, beside its label,
# every rotor's condition and remaining effectiveness.
#   rotorguard-campaign --preset family-double --seed 1 --out double.sqlite
#   rotorguard-train --data double.sqlite --preset family --out family.rgm
# config/models/family.rgm is this preset trained on four times that:
#   rotorguard-campaign --preset family-double --flights 3520 --seed 11 --vehicles-per-plant 880 --out double3520.sqlite
#   rotorguard-train --data double3520.sqlite --preset family --out config/models/family.rgm
# (flown from a copy of the preset with `flights: 3520`, which --flights
# equals: 13 min 23 s on 2 cores, 2.2 GB compact; trained in 61 min, best
# epoch 3 of 8, validation accuracy 0.864, 6.1 GB resident). Its figures are
# in README's "Each rotor's state".
# The effectiveness term is weighted 4: its binary cross-entropy against a
# soft target is small beside the classes' cross-entropy (a 0.05 error at
# e = 0.8, estimated 0.75, costs 0.007 before the weight).
name: family
description: causal TCN with per-rotor condition and effectiveness heads, for vehicles of any size
classes: "21"
input: {window: 572, stride: 64, hover_stride: 64, onset_stride: 8, onset_span: 250, vibration_products: true}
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
  patience: 0
  lr_decay: 0.6
  seeds: [1]
  threads: 2
  class_weights: none
