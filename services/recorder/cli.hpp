// rotorguard-recorder's command line: the options into a
// RecorderCommandLine; resolve() makes the node's options; report() says
// what a run recorded and gives the exit status.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "recorder/recorder_node.hpp"

namespace rotorguard::recorder {

struct RecorderCommandLine {
  RecorderOptions options;
  std::string encoding = "compact";
  std::string detections = "all";
  dds::VehicleShareOptions share;
};

const char* recorder_about();
void add_recorder_options(CLI::App& app, RecorderCommandLine& cl);
// Throws std::invalid_argument naming the option at fault.
RecorderOptions resolve(RecorderCommandLine& cl);
// 0 done, 3 done but steps were missing (gaps, a plant without its final step).
int report(const RecorderStats& s);

}  // namespace rotorguard::recorder
