// The controller's configuration file (config/controller/*.yaml): the vehicle
// model it assumes, its gains, its control rate and every vehicle's mission.
// Declared once in controller_schema(), which validates, documents
// (--print-schema) and defaults it; no DDS here.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "config/print_schema.hpp"
#include "config/schema.hpp"
#include "control/gains.hpp"
#include "control/mission.hpp"
#include "dynamics/vehicle.hpp"

namespace rotorguard::controller {

struct ControllerConfig {
  dynamics::VehicleParams vehicle = dynamics::VehicleParams::iris();  // the model the controller assumes
  std::map<std::uint32_t, dynamics::VehicleParams> vehicles;          // per vehicle, over `vehicle` (missions.vehicles[].vehicle)
  control::ControllerGains gains{};
  double control_rate_hz = 250.0;   // dt of the first step of a vehicle
  double peer_timeout_s = 30.0;     // longest wait for a plant to appear (0: forever)
  bool waypoints_relative_to_start = true;  // shift waypoint missions by each vehicle's start
  control::MissionConfig default_mission{};
  std::map<std::uint32_t, control::MissionConfig> missions;  // per-vehicle overrides
  // Fault-tolerant control (control/reaction.hpp), switched by the live
  // detection's debounced alarm: off, the detections are only watched.
  bool fault_reaction = false;
  double reaction_land_speed = 0.7;  // descent of a reaction that lands [m/s]
  // The vehicles that react ("all", or ids and ranges: dds::VehicleSet); the
  // others fly on as if the reaction were off (a campaign flying the same
  // faults with and without it).
  std::string reaction_vehicles = "all";
  // Lockstep: before each step of a reacting vehicle, wait until its
  // detections reach the state's stamp less reaction_lag_s and act on the one
  // stamped there (deterministic: the same run whatever the machine's load).
  // The inference service must publish every sample (stride 1) reliably; a
  // lag of one control period lets a commands model's sample have its command.
  bool reaction_wait = false;
  double reaction_lag_s = 0.004;
};

config::Schema controller_schema();
config::FileSchema controller_file_schema();
// Throws config errors naming file:line:key.
ControllerConfig load_controller_config(const std::string& path);

}  // namespace rotorguard::controller
