# The default model: a causal dilated 1D CNN on 128 ms of IMU (64 samples at
# 500 Hz, gyro and specific force). Dilations 1-2-4-8 give a receptive field of
# the whole window at four layers; a global average over the window summarises
# it (every input is a past sample: the model sees only what it will see live);
# balanced class weights because nominal windows are most of any recording.
name: default
description: causal dilated CNN, 64-sample window, 21 labels
classes: "21"
input: {window: 64, stride: 16, hover_stride: 64}
split: {train: 0.7, validation: 0.15, seed: 1}
network:
  - {kind: conv1d, filters: 24, kernel: 3, dilation: 1}
  - {kind: relu}
  - {kind: conv1d, filters: 32, kernel: 3, dilation: 2}
  - {kind: relu}
  - {kind: conv1d, filters: 32, kernel: 3, dilation: 4}
  - {kind: relu}
  - {kind: conv1d, filters: 32, kernel: 3, dilation: 8}
  - {kind: relu}
  - {kind: global_avg_pool}
  - {kind: dense, units: 64}
  - {kind: relu}
  - {kind: dense}
training:
  optimizer: adam
  learning_rate: 0.002
  batch: 128
  epochs: 40
  patience: 6
  seed: 1
  threads: 2
  class_weights: balanced
