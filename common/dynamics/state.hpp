// Plain state and command structs shared by the plant, the controller and their
// tests, with no DDS dependency. World NED, body FRD, SI units.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <cstdint>

namespace rotorguard::dynamics {

enum class Phase : std::uint8_t { kLanded, kAirborne, kCrashed, kFinished };

// Heading of a body FRD -> world NED attitude (ZYX Euler yaw) [rad].
[[nodiscard]] inline double yaw_of(const Eigen::Quaterniond& attitude) noexcept {
  const Eigen::Matrix3d r = attitude.toRotationMatrix();
  return std::atan2(r(1, 0), r(0, 0));
}

struct RigidBodyState {
  Eigen::Vector3d position{0, 0, 0};          // NED [m]; ground z = 0, airborne z < 0
  Eigen::Vector3d velocity{0, 0, 0};          // NED [m/s]
  Eigen::Quaterniond attitude{1, 0, 0, 0};    // body FRD -> world NED
  Eigen::Vector3d angular_velocity{0, 0, 0};  // body FRD [rad/s]
  std::array<double, 4> rotor_speed{};        // [rad/s]
  std::array<double, 4> rotor_angle{};        // propeller angle [rad] (drives imbalance faults)
  Phase phase = Phase::kLanded;
  double battery_voltage = 0.0;  // [V], filled by the plant
  double battery_current = 0.0;  // [A]
  Eigen::Vector3d wind{0, 0, 0};  // air velocity at the vehicle, NED [m/s], filled by the plant
};

// Normalised motor commands, rotors 1..4: 0 stopped, 1 maximum speed.
using MotorCommands = std::array<double, 4>;

}  // namespace rotorguard::dynamics
