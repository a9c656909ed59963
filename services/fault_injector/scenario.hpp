// A fault scenario: timed rotor faults per vehicle, from YAML.
//   events:
//     - vehicle: 1
//       fault: {condition: abrupt, rotor: 3, severity: 0.4, onset: 10.0}
// The fault keys are dynamics::rotor_fault_schema()'s.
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

struct Scenario {
  std::string name;
  std::vector<ScenarioEvent> events;
};

config::Schema scenario_schema();
// Throws config::ConfigError "file:line: key: what".
Scenario load_scenario(const std::string& path);

}  // namespace rotorguard::fault_injector
