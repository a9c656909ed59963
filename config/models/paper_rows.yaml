# The paper's own set-up on our data ("Fault Detection in Rotors of Quadcopter UAV Using Convolutional Neural Network", its section 4 and Table 3): single
# rows of its export columns (docs/architecture.md; the 23 numbers of a row, all but flight,
# time and the label), each classified on its own with the paper's network (3
# filters of kernel 3 with tanh along the row's features, then a dense softmax)
# and training (gradient descent, learning rate 0.04, momentum 0.2, batch 100,
# 300 epochs). 70/30 is by flight, the 30 split into validation and test, the
# same flights as the other presets; rows every 16 samples (every 64 of
# nominal ones), as the window presets take their windows.
#   rotorguard-train --data default.sqlite --preset config/models/paper_rows.yaml --out paper_rows.rgm
name: paper_rows
description: the paper's CNN on single rows of its export columns (row-level mode)
classes: "21"
input: {rows: true, stride: 16, hover_stride: 64}
split: {train: 0.7, validation: 0.15, seed: 1}
network:
  - {kind: conv1d, filters: 3, kernel: 3}
  - {kind: tanh}
  - {kind: flatten}
  - {kind: dense}
training:
  optimizer: sgd
  learning_rate: 0.04
  momentum: 0.2
  batch: 100
  epochs: 300
  patience: 0
  seed: 1
  threads: 2
  class_weights: none
