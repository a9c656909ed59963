// A training preset (config/models/*.yaml): the input windows, the split, the
// network and the optimisation.
//   name: default
//   input: {window: 64, stride: 8, hover_stride: 32, motor_commands: false}
//   split: {train: 0.7, validation: 0.15, seed: 1}
//   network:
//     - {kind: conv1d, filters: 16, kernel: 5, dilation: 1}
//     - {kind: relu}
//     - {kind: global_avg_pool}
//     - {kind: dense}          # units 0: the class count
//   training: {optimizer: adam, learning_rate: 0.001, batch: 128, epochs: 30,
//              lr_decay: 1, patience: 5, seed: 1, members: 1, threads: 2,
//              class_weights: balanced}   # or seeds: [1, 3] for an ensemble of those
//   heads: {rotors: true}   # per-rotor condition and effectiveness heads (cnn/heads.hpp)
//   decision: {min_fault_probability: 0}  # a fault label below it counts as hover
//     (min_fault_probability_for: {loss_signal: 0.8}: one condition's own)
#pragma once

#include <string>
#include <vector>

#include "labels/holds.hpp"
#include "cnn/trainer.hpp"
#include "config/schema.hpp"
#include "dataset/dataset.hpp"
#include "config/print_schema.hpp"

namespace rotorguard::train {

struct TrainConfig {
  std::string name = "model";
  std::string description;
  dataset::WindowSpec input;
  dataset::SplitSpec split;
  cnn::NetworkSpec network;  // empty: a fine-tuning preset (the network is the --init model's)
  // The file's defaults where they are not the trainer's own: 128 windows
  // per batch, at most 30 epochs.
  cnn::TrainerOptions trainer = [] {
    cnn::TrainerOptions t;
    t.batch_size = 128;
    t.epochs = 30;
    return t;
  }();
  std::string optimizer = "adam";  // training.optimizer: adam or sgd (trainer.optimizer is made from it)
  float learning_rate = 0.001f, momentum = 0.9f, weight_decay = 0.0f;
  float lr_decay = 1.0f;          // learning rate x lr_decay after every epoch: epoch e runs at lr x lr_decay^(e-1)
  int patience = 5;              // epochs without a better validation accuracy before stopping; 0: never
  bool balanced_classes = true;  // class weights inversely proportional to the training windows per class
  std::string classes = "21";    // "21" labels or "6" conditions
  int members = 1;               // networks trained with seeds seed .. seed+members-1; > 1: an ensemble
  std::vector<std::uint64_t> seeds;  // the members' seeds (training.seeds, else seed .. seed+members-1)
  double min_fault_probability = 0.0;  // decision.min_fault_probability: see labels::decide_label
  // decision.min_fault_probability_for: a condition's own (negative: none)
  labels::ConditionThresholds min_fault_probability_for = labels::kNoConditionThresholds;
  // decision.weight_for: the weight on a condition's labels' probabilities (1: none)
  labels::ConditionWeights condition_weight = labels::kNoConditionWeights;
};

config::Schema train_schema();
config::FileSchema train_file_schema();
// Throws config::ConfigError "file:line: key: what".
TrainConfig load_train_config(const std::string& path);

}  // namespace rotorguard::train
