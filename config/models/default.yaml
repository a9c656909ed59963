# The default model: a causal 1D CNN (a temporal convolutional network) on the
# last 1.14 s of IMU (572 samples at 500 Hz: gyro and specific force and four
# products derived from them; no motor commands, which not every vehicle
# publishes). rotorguard-inference runs it by default: it streams (below).
# config/models/default.rgm is this preset trained on the default campaign (880
# flights) by a -DROTORGUARD_CNN_NATIVE=ON build (the default; 2 members, 13-16
# min each on 2 cores when nothing else runs; a portable build takes about 2.4x
# longer), with these two commands from a fresh clone:
#   rotorguard-campaign --preset default --seed 1 --out default.sqlite
#   rotorguard-train --data default.sqlite --preset default --out config/models/default.rgm
# Done so on 2026-12-14 on a fresh 2-core VM: the recording had the data
# fingerprint of the one first trained on, and the weights came out bit for bit
# those of the first file, which had been made as seeds 1 and 3 trained one by
# one (when this preset was named `tcn`) and joined by `rotorguard-train
# --combine` (tests/integration/train_eval_test.cpp checks that the two ways
# agree). Results differ in the last bits on another CPU or a portable build.
# Its figures are in README's "The CNN" beside the other presets'. The earlier
# default network, a mean over a 512 ms window that cannot stream, is the
# `pooled` preset (config/models/pooled.yaml).
#
# Why this network (measured on the default campaign's held-out flights; the
# figures are in README's "The CNN"):
#  - Two networks (seeds 1 and 3), their logits averaged (seeds: [1, 3]): the
#    errors left are whole flights that one seed gets wrong and another
#    right. On the 6 conditions / 21 labels, seed 1 alone scored 0.9834 /
#    0.9714, seed 2 0.9854 / 0.9672, seed 3 0.9856 / 0.9692; seeds 1 and 3
#    0.9869 / 0.9777 with no fault missed and 0.35 false alarms per nominal
#    hour over 6 h. All three seeds scored 0.9878 / 0.9768 (0.52 per hour),
#    but in the live demo (config/demo.yaml) their alarm for the 45% abrupt
#    loss on rotor 1 named rotor 2 (86 ms of its windows did): seeds 2 and 3 alone call that
#    transient rotor 2 for 130-210 ms, seed 1 does not. Two networks cost
#    twice the multiply-adds per sample (56 k).
#  - It ends its time axis in last_step: the output is the newest time step of
#    a causal stack whose receptive field (570 samples) fits the window, so
#    rotorguard-inference runs it one sample at a time, each layer computing
#    only its newest column (cnn/streaming.hpp): 27.9 k multiply-adds per IMU
#    sample instead of 6.5 M per window, and exactly what the full window says.
#    The pooled preset averages its last layer over the window
#    (global_avg_pool), which depends on where the window starts and cannot
#    stream.
#  - 1.14 s of context at a quarter of the rate (avg_pool 4, then dilations 1 to
#    32): loss_signal's drop-outs come every 0.03-0.9 s; with 512 ms of context
#    one window in ten after its onset saw none and was called hover, with 1.14 s
#    one in twenty. Accuracy on the 21 labels 0.962 -> 0.972, hover windows
#    called faulty before a fault's onset 4742 -> 1740 (of 0.51 M).
#  - A sliding mean over the last 8 pooled steps (64 ms) before last_step: the
#    motor-line energies the front end measures, smoothed, not one sample of them.
#  - Vibration products (input.vibration_products): d(gyro_z)*d(accel_x),
#    d(gyro_z)*d(accel_y), d(gyro_x)*d(accel_z), d(gyro_y)*d(accel_z). A force
#    turning with a propeller at r yaws the airframe by r x F, so the signs of
#    the z products over a window say which rotor it is; without them the
#    network confused the diagonal rotors (1 and 2, 3 and 4) on half of its
#    abrupt windows; with them, on 0.1%.
#  - Windows every 8 samples in the 500 ms after a fault's onset (besides every
#    64): the first 100 ms decide detection latency, and one or two windows per
#    flight from there were not enough to learn them.
#  - Full-rate front end (kernel 7, dilations 1-2-4-8: 35 samples, 70 ms): the
#    faults that last are motor lines (each propeller's imbalance at its rotor's
#    speed, 126 Hz in hover; a lost share of effectiveness moves one of them, a
#    struck blade or a damaged propeller makes it strong), and telling 126 Hz
#    from 133 Hz needs that many samples at the full rate.
#  - A dense layer of 64, softmax over the 21 labels. 28.3 k parameters
#    (113 kB); 6.5 M multiply-adds per full window.
#  - No class weights and nominal windows as dense as faulty ones: nominal
#    flight is most of any flight, and balanced weights bought fault recall
#    with false alarms (hover recall 0.81 against 0.99).
#  - Adam 0.002, batch 128, the rate x 0.6 after each epoch; the best epoch by
#    validation accuracy is kept (the validation loss rises from the second
#    epoch on: the flights, not the network, limit it).
#  - The default campaign's 840 flights: with 420 the earlier network scored
#    0.948 on the 21 labels, with 840 0.962.
#  - Tried and not taken: a bilinear front end (conv1d 48 then `multiply`)
#    trained unstably at this learning rate and validated lower (0.908 against
#    0.912); a decaying rate alone on the earlier network (validation 0.934
#    against 0.939).
name: default
description: causal TCN, 572-sample window (full-rate front end, pooled dilated context, last step); streams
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
training:
  optimizer: adam
  learning_rate: 0.002
  batch: 128
  epochs: 8
  patience: 0
  lr_decay: 0.6
  seeds: [1, 3]
  threads: 2
  class_weights: none
