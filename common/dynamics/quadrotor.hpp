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

// How the propellers' residual imbalance (VehicleParams' rotors[i].imbalance)
// reaches the IMU. Its force turns with the propeller at ~100-200 Hz; resolved
// by the integrator it costs CVODE a step every few degrees of propeller
// turn. Its response is small and linear (the rigid body's inertia; the
// controller does not act at that frequency), so in closed form the force is
// added to the specific force (f / m) and its torque's integral to the body
// rates (I^-1 r x integral of f dt at the current rotor speed): the IMU sees
// the same lines, the integrated state stays free of them. A fault's imbalance
// (destabilize, abrupt) is large and is always integrated.
enum class ImbalanceModel { kClosedForm, kResolved };

class QuadrotorModel {
 public:
  explicit QuadrotorModel(const VehicleParams& params, ImbalanceModel imbalance = ImbalanceModel::kClosedForm);
  ImbalanceModel imbalance_model() const noexcept { return imbalance_; }
  // kClosedForm: what the residual imbalances add at state y to the body
  // rates [rad/s] and to the specific force [m/s^2] the IMU measures (zero
  // for kResolved, where they are in the state).
  void imbalance_response(const double* y, Eigen::Vector3d& rates, Eigen::Vector3d& specific_force) const noexcept;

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
  ImbalanceModel imbalance_;
};

// Gain of the quaternion-norm stabilisation term lambda (1 - |q|^2) q in q' [1/s]:
// keeps |q| = 1 without resetting the integrator.
inline constexpr double kQuatNormGain = 1.0;

}  // namespace rotorguard::dynamics
