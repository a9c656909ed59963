// Control allocation for a quadrotor: collective thrust and body torques to
// per-rotor thrusts and normalised motor commands.
//
// Geometry (docs/architecture.md, body FRD): rotor i at r_i pushes T_i along -z body, so it
// adds r_i x (0,0,-T_i) = (-y_i T_i, x_i T_i, 0) plus its drag torque
// direction_i * km * T_i about z. The 4x4 allocation matrix B maps the rotor
// thrusts to the wrench w = [roll torque, pitch torque, yaw torque, collective];
// it is inverted once, at construction.
//
// Saturation priority follows PX4's airmode-off allocator: roll/pitch first, with
// collective thrust only ever reduced to make room (never raised); roll/pitch are
// scaled down together only when that cannot fit; then as much yaw as fits.
#pragma once

#include <Eigen/Core>

#include <array>

#include "dynamics/state.hpp"
#include "dynamics/vehicle.hpp"

namespace rotorguard::control {

// Wrench indices.
inline constexpr int kRoll = 0;
inline constexpr int kPitch = 1;
inline constexpr int kYaw = 2;
inline constexpr int kThrust = 3;

// Whether the allocator could not deliver more (positive) or less (negative) of
// an axis than was asked; the rate and position loops stop integrating that way.
struct AxisSaturation {
  bool positive = false;
  bool negative = false;
};

struct MixerSaturation {
  AxisSaturation roll, pitch, yaw, thrust;
};

struct MixerOutput {
  std::array<double, 4> rotor_thrust{};  // allocated thrust per rotor [N]
  dynamics::MotorCommands command{};     // sqrt(T_i / T_max), 0..1 (rotor speed / max speed)
  Eigen::Vector4d wrench_achieved{0, 0, 0, 0};  // B * rotor_thrust [N m, N m, N m, N]
  MixerSaturation saturation{};
};

class QuadMixer {
 public:
  // Throws std::invalid_argument if the geometry cannot be inverted or a rotor
  // does not contribute to collective thrust (not a quadrotor layout).
  explicit QuadMixer(const dynamics::VehicleParams& vehicle);

  // thrust: collective along -z body [N]; torque: body FRD [N m].
  [[nodiscard]] MixerOutput mix(double thrust, const Eigen::Vector3d& torque) const noexcept;

  // Wrench [roll, pitch, yaw torque, collective] produced by given rotor thrusts.
  [[nodiscard]] Eigen::Vector4d wrench(const std::array<double, 4>& rotor_thrust) const noexcept;

  const Eigen::Matrix4d& allocation() const noexcept { return allocation_; }
  const Eigen::Matrix4d& allocation_inverse() const noexcept { return inverse_; }
  double max_rotor_thrust() const noexcept { return max_thrust_; }  // k * wmax^2 [N]

 private:
  // Largest collective shift s <= 0 along the thrust column keeping t + s*c in
  // [0, T_max]; false if none exists.
  bool fit_with_thrust_reduction(const Eigen::Vector4d& t, double& shift) const noexcept;

  Eigen::Matrix4d allocation_;  // B: rotor thrusts -> wrench
  Eigen::Matrix4d inverse_;     // B^-1: wrench -> rotor thrusts
  double max_thrust_;
};

}  // namespace rotorguard::control
