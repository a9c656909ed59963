// The controller's own estimate of each rotor's remaining effectiveness,
// from what it already has: the body rates of every state and the rotor
// thrusts its mixer asked. A rotor that gives a share e of the thrust asked
// of it makes a roll/pitch torque that the others must balance, and the rate
// loops find that balance: the torque the body actually felt,
//   tau = I w' + w x I w          (roll and pitch; w' from the rates),
// against the torque the thrusts asked would make,
//   tau = sum_i b_i T_i,  b_i = (-y_i, x_i)   (control/mixer.hpp),
// gives e for a rotor n with the others taken as nominal:
//   e_n = argmin sum_k lambda^k |tau_k - sum_{i != n} b_i T_i - e b_n T_n|^2,
// a one-parameter recursive least squares per rotor, forgetting over
// kMemory. The thrusts go through the motors' first-order lags (the vehicle
// file's up and down time constants, on rotor speed) before they count, and
// the rates and the torques through the same low-pass, so that neither leads
// the other. Disturbances (wind, turbulence, a propeller's imbalance) are
// noise to it: they average out over the memory but for their mean.
//
// A fixed-size state per vehicle: update() allocates nothing and takes no lock.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>

#include "dynamics/vehicle.hpp"

namespace rotorguard::control {

class EffectivenessEstimator {
 public:
  static constexpr double kMemory = 1.0;    // forgetting time constant [s]
  static constexpr double kFilter = 0.02;   // low-pass on the rates and the torques [s]
  static constexpr double kWarmUp = 0.5;    // data needed before an estimate [s]
  static constexpr double kRecent = 0.05;   // recent(): its forgetting time constant [s]

  explicit EffectivenessEstimator(const dynamics::VehicleParams& vehicle);

  // One control step: the body rates [rad/s] of this state, the time since
  // the last [s], and the thrusts the mixer asked of each rotor at the last
  // step (MixerOutput::rotor_thrust: what a healthy rotor would give) [N].
  void update(const Eigen::Vector3d& body_rates, const std::array<double, 4>& asked_thrust, double dt) noexcept;
  // Rotor `rotor` (1..4), the others taken as nominal: 0..1, NaN before
  // kWarmUp of data or without the excitation to tell.
  double estimate(int rotor) const noexcept;
  // The same fit over about the last kRecent alone: what the rotor gave of
  // its thrust since a fault that a detection names ~0.1 s after its onset
  // (a lost rotor: about 0, every other about 1 or more, clamped). NaN
  // before 2 kRecent of data or without the excitation to tell.
  double recent(int rotor) const noexcept;
  double max_thrust() const noexcept { return max_thrust_; }  // a rotor's top thrust [N]
  // Forgets everything (on the ground, after a stop).
  void reset() noexcept;
  // Forgets the estimates but keeps following the motors and the rates: the
  // estimate from then on (an alarm: what the rotor gives since the fault).
  void restart() noexcept;

 private:
  Eigen::Vector3d inertia_;
  std::array<Eigen::Vector2d, 4> arm_;  // b_i [m]
  double tau_up_, tau_down_;
  double max_thrust_;
  std::array<double, 4> speed_{};       // modelled rotor speed / top speed
  Eigen::Vector3d rate_filtered_{0, 0, 0};
  Eigen::Vector3d rate_filtered_last_{0, 0, 0};
  std::array<Eigen::Vector2d, 4> torque_filtered_{};  // b_i T_i, low-passed
  std::array<double, 4> p_{}, q_{};     // sum phi.phi and phi.r per rotor hypothesis
  std::array<double, 4> p_recent_{}, q_recent_{};  // the same over kRecent
  double seen_ = 0.0;                   // time of data since reset [s]
  bool primed_ = false;
};

}  // namespace rotorguard::control
