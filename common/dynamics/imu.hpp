// Discrete IMU model: white noise plus bias random walk per axis, as the PX4
// Gazebo IMU plugin parameterises them (noise densities in continuous time,
// discretised for the sample period), each axis saturating at the part's
// range. Deterministic for a seed.
#pragma once

#include <Eigen/Core>

#include <random>

#include "dynamics/vehicle.hpp"

namespace rotorguard::dynamics {

struct ImuReading {
  Eigen::Vector3d gyro;            // [rad/s], body FRD
  Eigen::Vector3d specific_force;  // [m/s^2], body FRD
};

class ImuModel {
 public:
  ImuModel(const ImuParams& params, double rate_hz, std::uint64_t seed);

  // One sample from the true body rate and true specific force.
  ImuReading sample(const Eigen::Vector3d& true_gyro, const Eigen::Vector3d& true_specific_force) noexcept;

  const Eigen::Vector3d& gyro_bias() const noexcept { return gyro_bias_; }
  const Eigen::Vector3d& accel_bias() const noexcept { return accel_bias_; }

 private:
  Eigen::Vector3d gaussian3() noexcept;

  double gyro_sigma_, accel_sigma_;          // white noise per sample
  double gyro_range_, accel_range_;          // saturation per axis
  double gyro_bias_step_, accel_bias_step_;  // bias random-walk increment per sample
  Eigen::Vector3d gyro_bias_{0, 0, 0}, accel_bias_{0, 0, 0};
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace rotorguard::dynamics
