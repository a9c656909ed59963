// rotorguard-eval as a library: its command line (add_eval_options fills an
// EvalRequest) and its run (run_eval: load the recording, classify its
// windows or read another classifier's scores, compute the metrics, write
// metrics.json, the report and optionally every window's prediction).
#pragma once

#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

#include "labels/holds.hpp"

namespace rotorguard::evaluate {

struct EvalRequest {
  std::string model_path, scores_path;  // exactly one of them
  std::string data, report;
  std::string split = "auto";           // auto, test, validation, all
  int stride = 4, timelines = 6;
  std::optional<double> hold_ms, min_fault_probability;
  std::vector<std::string> hold_for, min_fault_probability_for, weight_for;  // COND=value each
  double release_ms = 500;
  std::string arm = "in-air";
  double arm_after_takeoff_ms = labels::ArmGate::kDefaultAfterTakeoffMs;
  bool full_windows = false;
  std::string predictions_csv;
  std::string command_line;             // for the report
};

const char* eval_about();
void add_eval_options(CLI::App& app, EvalRequest& request);
// Prints the headline figures; throws std::runtime_error for bad input.
int run_eval(const EvalRequest& request);

}  // namespace rotorguard::evaluate
