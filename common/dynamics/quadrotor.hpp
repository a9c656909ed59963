// Continuous-time quadrotor dynamics: rigid body with quaternion attitude, four
// first-order motors with separate up/down time constants, thrust k w^2, drag
// torque km T, linear body drag and gravity. World NED, body FRD.
//
// State vector layout (kStateSize doubles):
//   [0..2] position NED [m]        [3..5] velocity NED [m/s]
//   [6..9] attitude q = w,x,y,z    [10..12] body rates FRD [rad/s]
//   [13..16] rotor speeds [rad/s]    [17..20] rotor angles [rad]
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dynamics/rotor_fault.hpp"
#include "dynamics/state.hpp"
#include "dynamics/vehicle.hpp"

namespace rotorguard::dynamics {

inline constexpr int kStateSize = 21;
namespace idx {
inline constexpr int kPos = 0, kVel = 3, kQuat = 6, kRate = 10, kRotor = 13, kAngle = 17;
}

// Everything the right-hand side needs besides the state; constant between
// control steps (the plant holds the inputs).
struct QuadrotorInputs {
  MotorCommands command{};              // normalised 0..1
  Eigen::Vector3d external_force{0, 0, 0};   // world NED [N]
  Eigen::Vector3d wind{0, 0, 0};             // air velocity, world NED [m/s]: drag acts on v - wind
  bool pinned_to_ground = false;        // landed: body held, motors still spin
  const FaultSchedule* faults = nullptr;  // rotor faults, or none
};

class QuadrotorModel {
 public:
  explicit QuadrotorModel(const VehicleParams& params);

  const VehicleParams& params() const noexcept { return p_; }

  // ydot = f(y). When accel_world is given it receives dv/dt (NED) for the IMU.
  void derivatives(double t, const double* y, const QuadrotorInputs& in, double* ydot,
                   Eigen::Vector3d* accel_world = nullptr) const noexcept;

  // Per-rotor thrust along body -z [N] at t, faults included. With vibration
  // given, it also receives each rotor's fault imbalance force per unit speed
  // squared (FaultSchedule::imbalance), so that derivatives() asks once.
  Eigen::Vector4d rotor_thrusts(double t, const double* y, const QuadrotorInputs& in,
                                Eigen::Vector4d* vibration = nullptr) const noexcept;
  // Total rotor thrust along body -z [N] for rotor speeds in y (healthy rotors).
  double total_thrust(const double* y) const noexcept;
  // Body torque [N m] from rotor speeds w.
  Eigen::Vector3d rotor_torque(const double* w) const noexcept;

  static void pack(const RigidBodyState& s, double* y) noexcept;
  static void unpack(const double* y, RigidBodyState& s) noexcept;

 private:
  VehicleParams p_;
  Eigen::Vector3d inertia_inv_;
  // Column i: torque per newton of rotor i's thrust (r x (-z) + dir*km*z).
  Eigen::Matrix<double, 3, 4> torque_per_thrust_;
  double hover_speed_;  // rotor speed at which 4 rotors carry the weight [rad/s]
};

// Gain of the quaternion-norm stabilisation term lambda (1 - |q|^2) q in q' [1/s]:
// keeps |q| = 1 without resetting the integrator.
inline constexpr double kQuatNormGain = 1.0;

}  // namespace rotorguard::dynamics
