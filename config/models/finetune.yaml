# Fine-tuning a trained model on a few flights of another vehicle, rate or
# autopilot (an imported log's, a campaign of a fitted vehicle's):
#   rotorguard-train --init config/models/px4-250.rgm --data mine.sqlite --preset finetune --out mine.rgm
# The network, its input window, channels and normalisation are the --init
# model's (this preset has no network); each of its networks (as many as the
# model has, with their seeds; the seeds below only with --members) starts
# from the model's weights and trains a few epochs at a tenth of the learning rate the
# model presets start from, so that a few flights adjust it rather than
# overwrite it. The split is by flight as elsewhere; the decision rule is the
# model's unless --min-fault-probability says otherwise.
name: finetune
description: a trained model fine-tuned on new flights (--init)
classes: "21"
input: {stride: 16, hover_stride: 32, onset_stride: 4, onset_span: 125}
split: {train: 0.7, validation: 0.15, seed: 1}
training:
  optimizer: adam
  learning_rate: 0.0002
  batch: 64
  epochs: 4
  patience: 0
  lr_decay: 0.8
  seeds: [1, 3]
  threads: 2
  class_weights: none
