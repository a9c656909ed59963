// Online rotor effectiveness from rates and asked thrusts (see effectiveness.hpp).
#include "control/effectiveness.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rotorguard::control {

EffectivenessEstimator::EffectivenessEstimator(const dynamics::VehicleParams& v)
    : inertia_(v.inertia),
      tau_up_(std::max(v.motor_tau_up, 1e-4)),
      tau_down_(std::max(v.motor_tau_down, 1e-4)),
      max_thrust_(v.max_thrust_per_rotor()) {
  for (std::size_t i = 0; i < 4; ++i) arm_[i] = Eigen::Vector2d(-v.rotors[i].position.y(), v.rotors[i].position.x());
  reset();
}

void EffectivenessEstimator::reset() noexcept {
  speed_.fill(0.0);
  rate_filtered_.setZero();
  rate_filtered_last_.setZero();
  for (auto& t : torque_filtered_) t.setZero();
  primed_ = false;
  restart();
}

void EffectivenessEstimator::restart() noexcept {
  p_.fill(0.0);
  q_.fill(0.0);
  p_recent_.fill(0.0);
  q_recent_.fill(0.0);
  seen_ = 0.0;
}

void EffectivenessEstimator::update(const Eigen::Vector3d& w, const std::array<double, 4>& asked, double dt) noexcept {
  if (!(dt > 0.0) || !std::isfinite(dt) || !w.allFinite()) return;
  std::array<Eigen::Vector2d, 4> torque;
  for (std::size_t i = 0; i < 4; ++i) {
    // The rotor's speed follows the speed asked through its lag; thrust goes as speed^2.
    const double t_asked = std::isfinite(asked[i]) ? std::clamp(asked[i], 0.0, max_thrust_) : 0.0;
    const double target = std::sqrt(t_asked / max_thrust_);
    const double tau = target > speed_[i] ? tau_up_ : tau_down_;
    speed_[i] += (target - speed_[i]) * std::min(1.0, dt / tau);
    torque[i] = arm_[i] * (max_thrust_ * speed_[i] * speed_[i]);
  }
  const double a = dt / (kFilter + dt);
  if (!primed_) {
    // The filters start where the signals are: no step into the first derivative.
    rate_filtered_ = w;
    rate_filtered_last_ = w;
    torque_filtered_ = torque;
    primed_ = true;
    return;
  }
  rate_filtered_ += a * (w - rate_filtered_);
  for (std::size_t i = 0; i < 4; ++i) torque_filtered_[i] += a * (torque[i] - torque_filtered_[i]);
  const Eigen::Vector3d w_dot = (rate_filtered_ - rate_filtered_last_) / dt;
  rate_filtered_last_ = rate_filtered_;
  const Eigen::Vector3d iw = inertia_.cwiseProduct(rate_filtered_);
  const Eigen::Vector2d felt = (inertia_.cwiseProduct(w_dot) + rate_filtered_.cross(iw)).head<2>();
  Eigen::Vector2d all = Eigen::Vector2d::Zero();
  for (const auto& t : torque_filtered_) all += t;
  const double lambda = std::exp(-dt / kMemory), lambda_recent = std::exp(-dt / kRecent);
  for (std::size_t n = 0; n < 4; ++n) {
    const Eigen::Vector2d& phi = torque_filtered_[n];
    const Eigen::Vector2d residual = felt - (all - phi);
    p_[n] = lambda * p_[n] + phi.squaredNorm() * dt;
    q_[n] = lambda * q_[n] + phi.dot(residual) * dt;
    p_recent_[n] = lambda_recent * p_recent_[n] + phi.squaredNorm() * dt;
    q_recent_[n] = lambda_recent * q_recent_[n] + phi.dot(residual) * dt;
  }
  seen_ += dt;
}

double EffectivenessEstimator::estimate(int rotor) const noexcept {
  if (rotor < 1 || rotor > 4 || seen_ < kWarmUp) return std::numeric_limits<double>::quiet_NaN();
  const auto n = std::size_t(rotor - 1);
  // Excitation: at least its arm times a tenth of its top thrust, over the warm-up.
  const double enough = 1e-2 * arm_[n].squaredNorm() * max_thrust_ * max_thrust_ * kWarmUp;
  if (!(p_[n] > enough)) return std::numeric_limits<double>::quiet_NaN();
  return std::clamp(q_[n] / p_[n], 0.0, 1.0);
}

double EffectivenessEstimator::recent(int rotor) const noexcept {
  if (rotor < 1 || rotor > 4 || seen_ < 2.0 * kRecent) return std::numeric_limits<double>::quiet_NaN();
  const auto n = std::size_t(rotor - 1);
  // Excitation: as estimate()'s, over kRecent.
  const double enough = 1e-2 * arm_[n].squaredNorm() * max_thrust_ * max_thrust_ * kRecent;
  if (!(p_recent_[n] > enough)) return std::numeric_limits<double>::quiet_NaN();
  return std::clamp(q_recent_[n] / p_recent_[n], 0.0, 1.0);
}

}  // namespace rotorguard::control
