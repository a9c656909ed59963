// Physical parameters of a quadrotor, loaded from a vehicle YAML file.
// Frames and numbering follow docs/architecture.md: body FRD, rotors in PX4 quad-X order
// (1 front-right CCW, 2 rear-left CCW, 3 front-left CW, 4 rear-right CW).
// The default vehicle (config/vehicles/iris.yaml) is the PX4 SITL Iris.
#pragma once

#include <Eigen/Core>

#include <array>
#include <optional>
#include <string>

#include "config/schema.hpp"
#include "dynamics/imu_pipeline_params.hpp"
#include "config/print_schema.hpp"

namespace rotorguard::dynamics {

inline constexpr int kRotors = 4;
inline constexpr double kGravity = 9.80665;  // [m/s^2], standard gravity

struct Rotor {
  Eigen::Vector3d position{0, 0, 0};  // hub in body FRD [m]
  // +1: spins CCW seen from above, its drag torque on the body is +z (FRD);
  // -1: CW, drag torque -z. PX4's KM sign.
  int direction = 1;
  // Residual imbalance of the propeller as fitted: the in-plane force it makes
  // at hover speed [N], turning with the propeller and growing with the square
  // of its speed. No propeller is perfectly balanced; this is the motor line
  // every flight log's IMU spectrum shows, and what makes a rotor's speed
  // visible in the IMU.
  double imbalance = 0.0;
};

struct ImuParams {
  double gyro_noise_density = 1.8665e-4;   // [rad/s/sqrt(Hz)]
  double gyro_random_walk = 3.8785e-5;     // bias random walk [rad/s^2/sqrt(Hz)]
  double accel_noise_density = 0.00186;    // [m/s^2/sqrt(Hz)]
  double accel_random_walk = 0.006;        // bias random walk [m/s^3/sqrt(Hz)]
  // Each axis saturates here, as a MEMS part does (a vehicle spinning on
  // three rotors can turn faster than 2000 deg/s).
  double gyro_range = 34.9066;             // [rad/s] (2000 deg/s)
  double accel_range = 156.9064;           // [m/s^2] (16 g)
};

struct VehicleParams {
  std::string name = "iris";
  double mass = 1.5;                                           // [kg]
  Eigen::Vector3d inertia{0.029125, 0.029125, 0.055225};       // diagonal, body FRD [kg m^2]
  std::array<Rotor, kRotors> rotors{};
  double thrust_constant = 5.84e-6;   // thrust = k * omega^2 [N s^2]
  double moment_constant = 0.06;      // drag torque = km * thrust [m]
  double motor_tau_up = 0.0125;       // first-order lag when speeding up [s]
  double motor_tau_down = 0.025;      // ... when slowing down [s]
  double max_rotor_speed = 1100.0;    // [rad/s]
  Eigen::Vector3d linear_drag{0.1, 0.1, 0.15};  // body-frame drag, F = -c v_body [N s/m]
  // Rotational drag of the body and the propellers' in-plane drag, quadratic:
  // torque = -c w|w| per body axis [N m s^2]. It is what bounds the spin of a
  // vehicle that gave up yaw (a lost rotor); none by default.
  Eigen::Vector3d angular_drag{0.0, 0.0, 0.0};
  double crash_speed = 2.0;           // touchdown vertical speed above this is a crash [m/s]
  double crash_tilt = 1.0;            // touchdown tilt above this is a crash [rad]
  ImuParams imu{};
  // The autopilot's IMU pipeline the stream comes through (imu.pipeline, a
  // profile in config/imu/); none: the truth point-sampled at the plant's imu_rate.
  std::optional<ImuPipelineParams> imu_pipeline;

  // PX4 Iris geometry and constants (docs/architecture.md).
  static VehicleParams iris();
  double max_thrust_per_rotor() const { return thrust_constant * max_rotor_speed * max_rotor_speed; }
  double hover_thrust_per_rotor() const { return mass * kGravity / kRotors; }
};

config::Schema vehicle_schema();
// The vehicle file as --print-schema names it.
config::FileSchema vehicle_file_schema();
// Loads and validates a vehicle YAML; throws config::ConfigError.
VehicleParams load_vehicle(const std::string& path);

}  // namespace rotorguard::dynamics
