// The plant and controller configurations the integration tests fly: Iris
// vehicles in lockstep, the paper's Table 1 gains.
#pragma once

#include <cstdint>
#include <string>

#include "process.hpp"

namespace rotorguard::testing {

// `count` Iris with ids 1.., 4 m apart, in lockstep for `duration` s.
inline std::string plant_yaml(double duration, int count, std::uint64_t seed, double peer_timeout = 20) {
  return "clock: lockstep\nduration: " + std::to_string(duration) + "\nseed: " + std::to_string(seed) +
         "\npeer_timeout: " + std::to_string(peer_timeout) + "\nvehicles:\n  - model: " +
         source("config/vehicles/iris.yaml") + "\n    id: 1\n    count: " + std::to_string(count) +
         "\n    spacing: 4.0\n";
}

// Every vehicle flies `mission` (a YAML flow map).
inline std::string controller_yaml(const std::string& mission = "{type: hover, altitude_m: 5.0}") {
  return "vehicle: " + source("config/vehicles/iris.yaml") + "\ngains: " + source("config/gains/paper_table1.yaml") +
         "\nmissions:\n  default: " + mission + "\n";
}

}  // namespace rotorguard::testing
