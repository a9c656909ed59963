// A family of quad-X vehicles around a base vehicle file: each flight of a
// campaign (its `vehicle_family:`) draws its own vehicle from it, so that a
// model learns rotor faults of many airframes instead of one. Shipped:
// config/vehicles/quadx-family.yaml, 0.5-3 kg around the Iris.
//
// The draw keeps a vehicle physically whole rather than drawing every number
// apart (a 3 kg vehicle on the Iris's propellers could not lift itself):
//  - mass m uniform in `mass`; size s = (m / base mass)^size_exponent times a
//    `size_jitter` draw: arm positions scale with s (quad-X arms of 250 mm at
//    0.5 kg, 450 mm at 1.5 kg, 650 mm at 3 kg are an exponent of about 0.5);
//  - inertia = base inertia x (m / base mass) x s^2, each axis times its own
//    `inertia_jitter` draw;
//  - max rotor speed = base x s^speed_exponent x `speed_jitter` (larger
//    propellers turn slower), thrust constant from a thrust-to-weight ratio at
//    that speed (`thrust_to_weight`): k = ratio m g / (4 w_max^2), so every
//    drawn vehicle hovers at 1 / sqrt(ratio) of its top speed;
//  - moment constant uniform in `moment_constant`; motor time constants:
//    `motor_tau_up` x s (larger motors are slower), down = up x `tau_down_ratio`;
//  - each rotor's residual imbalance a fraction (`imbalance_fraction`) of its
//    hover thrust (the Iris: 0.26-0.38 N of 3.7 N, 7-10%);
//  - linear drag = base x s^2 x `drag_jitter`;
//  - IMU noise densities and random walks: base x a log-uniform draw in
//    `gyro_noise_scale` / `accel_noise_scale`;
//  - the IMU pipeline: one of `imu_pipelines` (profiles, config/imu/), or the
//    base vehicle's.
// Ranges are [lo, hi], drawn uniformly ([x, x] fixes a value). A flight's
// vehicle depends only on the family, the campaign seed and the vehicle id.
#pragma once

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "config/schema.hpp"
#include "dynamics/vehicle.hpp"
#include "config/print_schema.hpp"

namespace rotorguard::dynamics {

struct FamilyRange {
  double lo = 1, hi = 1;
};

struct VehicleFamily {
  std::string name, description;
  std::string base_path;  // resolved
  VehicleParams base;
  FamilyRange mass{0.5, 3.0};                  // [kg]
  double size_exponent = 0.5;
  FamilyRange size_jitter{0.9, 1.1};
  FamilyRange inertia_jitter{0.85, 1.15};
  double speed_exponent = -1.0;
  FamilyRange speed_jitter{0.9, 1.1};
  FamilyRange thrust_to_weight{1.8, 2.8};
  FamilyRange moment_constant{0.04, 0.08};     // [m]
  FamilyRange motor_tau_up{0.010, 0.020};      // [s] at the base's size
  FamilyRange tau_down_ratio{1.6, 2.4};
  FamilyRange imbalance_fraction{0.03, 0.12};  // of the hover thrust per rotor
  FamilyRange drag_jitter{0.7, 1.4};
  FamilyRange gyro_noise_scale{0.5, 3.0};      // log-uniform
  FamilyRange accel_noise_scale{0.5, 3.0};     // log-uniform
  std::vector<std::string> imu_pipelines;      // resolved; empty: the base's
};

config::Schema vehicle_family_schema();
config::FileSchema vehicle_family_file_schema();
// Loads and validates a family YAML; throws config::ConfigError "file:line: key: what".
VehicleFamily load_vehicle_family(const std::string& path);

struct DrawnVehicle {
  VehicleParams params;
  std::string pipeline_path;  // the drawn IMU pipeline profile; empty: none
};

// Vehicle `id`'s draw for a campaign of `seed`: the same on every machine.
DrawnVehicle draw_vehicle(const VehicleFamily& family, std::uint64_t seed, std::uint32_t id);

// A vehicle file (config/vehicles/ format, load_vehicle reads it back to the
// last bit: numbers written with 17 digits) of `p`, its IMU pipeline
// `pipeline_path` (empty: none); `comment` heads it.
std::string vehicle_yaml(const VehicleParams& p, const std::string& pipeline_path, const std::string& comment = {});

}  // namespace rotorguard::dynamics
