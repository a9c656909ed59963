// rotorguard-inference's command line: every option into an
// InferenceCommandLine, then resolve() makes the node's options (the
// defaults that follow from the source, the shipped models, the domain);
// log_summary() says what a run did when it ends.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "dds/participant.hpp"
#include "inference/inference_node.hpp"

namespace rotorguard::inference {

struct InferenceCommandLine {
  InferenceOptions o;
  std::string source = "rotorguard", imu_rate, when_full = "drop", arm = "in-air";
  std::vector<std::string> hold_for, min_fault_probability_for, weight_for;  // COND=value each
  dds::VehicleShareOptions share;
};

const char* inference_about();
void add_inference_options(CLI::App& app, InferenceCommandLine& cl);
// After parsing; throws std::invalid_argument naming the option at fault.
InferenceOptions resolve(const CLI::App& app, InferenceCommandLine& cl);
void log_summary(const InferenceStats& s, const InferenceNode& node, const InferenceOptions& o);

}  // namespace rotorguard::inference
