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
//
// Fault tolerance: set_effectiveness() tells the mixer each rotor's remaining
// share of its thrust (and drag torque), and the allocation becomes B diag(e):
// a weak rotor is commanded harder and the others make up what it cannot give.
// Then the allocation is a box-constrained weighted least-squares problem,
// solved exactly (every rotor free, at zero or at full: 3^4 active sets):
// roll and pitch first, thrust next, yaw last, so that a weak rotor costs
// heading before height (the nominal allocator would cut the collective to
// keep yaw). A rotor below kLostBelow is lost: its command is 0 and yaw is
// given up (every yaw torque asked is reported unallocated, saturated both
// ways). With every rotor nominal the allocator above is used, unchanged.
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
  std::array<double, 4> rotor_thrust{};  // thrust asked of each motor [N] (what a healthy rotor would give)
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

  // A rotor whose effectiveness is below this is lost.
  static constexpr double kLostBelow = 0.1;
  // Each rotor's remaining effectiveness, 0..1 (1: nominal; values outside
  // are clamped, NaN is 1). At most one rotor can be lost: with two below
  // kLostBelow the one of the lower effectiveness is lost and the other is
  // taken at kLostBelow. Allocates nothing.
  void set_effectiveness(const std::array<double, 4>& effectiveness) noexcept;
  const std::array<double, 4>& effectiveness() const noexcept { return effectiveness_; }
  // 0-based index of the lost rotor, or -1.
  int lost_rotor() const noexcept { return lost_; }

  // Wrench [roll, pitch, yaw torque, collective] produced by given rotor thrusts.
  [[nodiscard]] Eigen::Vector4d wrench(const std::array<double, 4>& rotor_thrust) const noexcept;

  const Eigen::Matrix4d& allocation() const noexcept { return allocation_; }
  const Eigen::Matrix4d& allocation_inverse() const noexcept { return inverse_; }
  double max_rotor_thrust() const noexcept { return max_thrust_; }  // k * wmax^2 [N]

 private:
  // Largest collective shift s <= 0 along the thrust column keeping t + s*c in
  // [0, T_max]; false if none exists.
  bool fit_with_thrust_reduction(const Eigen::Vector4d& t, double& shift) const noexcept;
  // The fault-tolerant allocation (weighted least squares in the box).
  std::array<double, 4> allocate_tolerant(const Eigen::Vector4d& demanded) const noexcept;

  void rebuild() noexcept;

  Eigen::Matrix4d nominal_;     // B of healthy rotors: rotor thrusts -> wrench
  Eigen::Matrix4d nominal_inverse_;
  Eigen::Matrix4d allocation_;  // B diag(e): motor thrusts -> wrench
  Eigen::Matrix4d inverse_;     // its inverse (a lost rotor: its row and the yaw column zero)
  double max_thrust_;
  // The fault-tolerant allocation's weight of a roll or pitch torque error
  // [1/m^2] against a thrust error: kTorqueWeight / (mean rotor arm)^2.
  static constexpr double kTorqueWeight = 9.0;
  double torque_weight_ = 0.0;
  std::array<double, 4> effectiveness_{1.0, 1.0, 1.0, 1.0};
  int lost_ = -1;
  bool tolerant_ = false;  // an effectiveness below 1: allocate_tolerant()
};

}  // namespace rotorguard::control
