# The pooled model: a causal 1D CNN on 512 ms of IMU (256 samples at 500 Hz,
# gyro and specific force and four products derived from them; no motor
# commands, which not every vehicle publishes), ending in a mean over its
# window. It was the default preset before the streaming network (now
# `default`, config/models/default.yaml) beat it on accuracy and false alarms in README's
# "The CNN"; its mean depends on where the window starts, so it cannot stream
# and rotorguard-inference runs it a whole window per sample. Its model no
# longer ships; it was trained on the 840-flight version of the default
# campaign (`flights: 840`, `labels: {hover: 1, ...}`, no
# `gain_switch.share_of_hover`):
#   rotorguard-campaign --preset SPEC840.yaml --seed 1 --out default840.sqlite
#   rotorguard-train --data default840.sqlite --preset pooled --out pooled.rgm
#
# Why this network (measured on the default campaign's held-out flights; the
# figures are in README's "The CNN"):
#  - Vibration products (input.vibration_products): d(gyro_z)*d(accel_x),
#    d(gyro_z)*d(accel_y), d(gyro_x)*d(accel_z), d(gyro_y)*d(accel_z). A force
#    turning with a propeller at r yaws the airframe by r x F, so the signs of
#    the z products over a window say which rotor it is; without them the
#    network confused the diagonal rotors (1 and 2, 3 and 4) on half of its
#    abrupt windows; with them, on 0.1%. Stabilize's rotor errors went from
#    17% to 9%.
#  - Windows every 4 samples in the 500 ms after a fault's onset (besides
#    every 32): the first 100 ms decide detection latency, and one or two
#    windows per flight from there were not enough to learn them. With both
#    changes, on the same recording, the median latency of failure went from
#    96 to 27 ms and of abrupt from 74 to 16 ms.
#  - Full-rate front end (kernel 7, dilations 1-2-4-8: 35 samples, 70 ms): the
#    faults that last are motor lines (each propeller's imbalance at its
#    rotor's speed, 126 Hz in hover; a lost share of effectiveness moves one of
#    them, a struck blade or a damaged propeller makes it strong), and telling
#    126 Hz from 133 Hz needs that many samples at the full rate.
#  - Then an average over 4 samples and dilations 1-16 at 125 Hz: the context
#    of the last 512 ms (a drop-out of loss_signal, the kick of an abrupt
#    onset) at a quarter of the cost. Against 256 ms at the full rate (dilations
#    to 32, same cost): validation accuracy 0.899 vs 0.880.
#  - A global average over the window, a dense layer of 64, softmax over the 21
#    labels. 25.2k parameters (107 kB), 2.7 M multiply-adds per window.
#  - No class weights and nominal windows as dense as faulty ones: nominal
#    flight is most of any flight, and balanced weights bought fault recall
#    with false alarms (hover recall 0.81 against 0.99).
#  - Adam 0.002, batch 128; the best epoch by validation accuracy is kept.
#  - The default campaign's 840 flights: with 420 the network overfitted
#    (train 0.97, validation 0.91 from the third epoch on) and scored 0.948 on
#    the 21 labels; with 840, 0.962, and false alarms fell from 6.1 to 4.1 per
#    nominal hour.
#  - Tried and not taken: a bilinear front end (conv1d 48 then `multiply`)
#    trained unstably at this learning rate and validated lower (0.908 against
#    0.912).
name: pooled
description: causal CNN, 256-sample window (full-rate front end, pooled context), 21 labels
classes: "21"
input: {window: 256, stride: 32, hover_stride: 32, onset_stride: 4, onset_span: 250, vibration_products: true}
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
  - {kind: global_avg_pool}
  - {kind: dense, units: 64}
  - {kind: relu}
  - {kind: dense}
training:
  optimizer: adam
  learning_rate: 0.002
  batch: 128
  epochs: 12
  patience: 3
  seed: 1
  threads: 2
  class_weights: none
