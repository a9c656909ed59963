// rotorguard-train as a library: its command line (add_train_options fills a
// TrainRequest) and its run (run_train: train a preset's network, or its
// members, on a recording's windows and write the model file; or join
// trained models into an ensemble).
#pragma once

#include <CLI/CLI.hpp>

#include <atomic>
#include <string>
#include <vector>

namespace rotorguard::train {

struct TrainRequest {
  std::string data, preset, out;
  int epochs = 0, threads = 0, patience = -1, members = 0;  // 0 (patience -1): the preset's
  bool progress = true;
  std::vector<std::string> combine;  // instead of training: the models to join
  std::string init_path;             // fine-tune from this model
  double min_fault_probability = -1.0;  // < 0: the preset's (or model's)
  std::vector<std::string> min_fault_probability_for, weight_for;  // COND=value each
  std::string dump;                  // --dump-windows PREFIX
  std::string command_line;          // recorded in the model file
  const std::atomic<bool>* stop = nullptr;  // a stop request ends training without a model
};

const char* train_about();
void add_train_options(CLI::App& app, TrainRequest& request);
// Throws std::runtime_error for bad input or a stop request.
int run_train(const TrainRequest& request);

}  // namespace rotorguard::train
