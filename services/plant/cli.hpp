// rotorguard-plant's command line: the options into a PlantCommandLine;
// resolve() loads the plant file with the overrides given; report() says
// what a run did and gives the exit status.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "plant/plant_node.hpp"

namespace rotorguard::plant {

struct PlantCommandLine {
  std::string config_path = "config/plant/hover.yaml";
  PlantNodeOptions options;
  std::string clock;
  double duration = -1;  // < 0: the file's
  long long seed = -1;   // < 0: the file's
};

const char* plant_about();
void add_plant_options(CLI::App& app, PlantCommandLine& cl);
// The plant file with the overrides; throws config errors and
// std::runtime_error (lockstep without a finite duration).
PlantConfig resolve(PlantCommandLine& cl);
// 0 done, 1 the run ended early (a lockstep peer that stopped answering), 3
// a recorder missed steps (the run's recording is incomplete).
int report(const RunStats& s);

}  // namespace rotorguard::plant
