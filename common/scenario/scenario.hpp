// A fault scenario: timed rotor faults, controller gain switches and wind changes
// per vehicle, from YAML.
//   name: my-scenario
//   events:
//     - vehicle: 1
//       fault: {condition: abrupt, rotor: 3, severity: 0.4, onset: 10.0}
//   gains:
//     - {vehicle: 1, at: 10.0, file: ../gains/paper_table2.yaml}
//   winds:
//     - {vehicle: 1, at: 20.0, wind: {speed: 6, direction: 1.57, turbulence_w20: 8}}
// The fault keys are dynamics::rotor_fault_schema()'s, the wind keys
// dynamics::wind_schema()'s; gain files are validated here, so a bad one stops
// the injector, not the controller.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "config/schema.hpp"
#include "dynamics/rotor_fault.hpp"
#include "dynamics/wind.hpp"
#include "config/print_schema.hpp"

namespace rotorguard::scenario {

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

// From at_s on, the vehicle's wind is `wind` (steady, turbulence, gusts).
struct WindChange {
  std::uint32_t vehicle_id = 1;
  double at_s = 0.0;
  dynamics::WindParams wind;
};

struct Scenario {
  std::string name;
  std::uint64_t seed = 0;  // drawn from a campaign spec with this seed; 0: from a file
  std::vector<ScenarioEvent> events;
  std::vector<GainSwitch> gains;
  std::vector<WindChange> winds;
};

config::Schema scenario_schema();
config::FileSchema scenario_file_schema();
// Throws config::ConfigError "file:line: key: what".
Scenario load_scenario(const std::string& path);
// A gain switch from a validated gains file.
GainSwitch gain_switch_from_file(std::uint32_t vehicle_id, double at_s, const std::string& file);

}  // namespace rotorguard::scenario
