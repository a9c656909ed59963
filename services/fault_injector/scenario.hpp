// A fault scenario: timed rotor faults per vehicle, from YAML.
//   events:
//     - vehicle: 1
//       fault: {condition: abrupt, rotor: 3, severity: 0.4, onset: 10.0}
//   gains:
//     - {vehicle: 1, at: 10.0, file: ../gains/paper_table2.yaml}
// The fault keys are dynamics::rotor_fault_schema()'s; gain files are
// validated here, so a bad one stops the injector, not the controller.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "config/schema.hpp"
#include "dynamics/rotor_fault.hpp"

namespace rotorguard::fault_injector {

struct ScenarioEvent {
  std::uint32_t vehicle_id = 1;
  dynamics::RotorFault fault;
};

// A controller gain switch: the paper's way of injecting a fault.
struct GainSwitch {
  std::uint32_t vehicle_id = 1;
  double at_s = 0.0;
  std::string name;        // the gain set's name
  std::string gains_yaml;  // the gain file's text, validated at load
};

struct Scenario {
  std::string name;
  std::vector<ScenarioEvent> events;
  std::vector<GainSwitch> gains;
};

config::Schema scenario_schema();
// Throws config::ConfigError "file:line: key: what".
Scenario load_scenario(const std::string& path);

}  // namespace rotorguard::fault_injector
