# The paper's network and training ("Fault Detection in Rotors of Quadcopter UAV Using Convolutional Neural Network", its Table 3 and section 4): three
# filters of kernel 3 with tanh, gradient descent with learning rate 0.04 and
# momentum 0.2, batch 100, 300 epochs, 70/30 split. The paper classifies single
# rows in WEKA; here the same network sees a short IMU window (16 samples, 32 ms)
# so that its convolution has a time axis to run along. 70/30 is by flight, with
# the 30 split into validation and test.
name: paper
description: the paper's CNN (3 filters, kernel 3, tanh; GD lr 0.04, momentum 0.2, batch 100, 300 epochs)
classes: "21"
input: {window: 16, stride: 16, hover_stride: 64}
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
