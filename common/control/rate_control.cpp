// Roll/pitch rate PI loops (see rate_control.hpp).
#include "control/rate_control.hpp"

#include <algorithm>
#include <cmath>

namespace rotorguard::control {

void RateControl::set_gains(const PidGains& roll, const PidGains& pitch) noexcept {
  p_ = {roll.p, pitch.p};
  i_ = {roll.i, pitch.i};
  limit_ = {roll.integrator_limit, pitch.integrator_limit};
  // A tighter limit in the new set applies at once; the rest of the state carries over.
  set_integral(integral_);
}

void RateControl::set_integral(const Eigen::Vector2d& integral) noexcept {
  for (int k = 0; k < 2; ++k) integral_[k] = std::clamp(integral[k], -limit_[k], limit_[k]);
}

Eigen::Vector2d RateControl::update(const Eigen::Vector2d& rate, const Eigen::Vector2d& rate_setpoint,
                                    double dt, const MixerSaturation& saturation,
                                    bool freeze_integrator) noexcept {
  const Eigen::Vector2d error = rate_setpoint - rate;
  const Eigen::Vector2d torque = p_.cwiseProduct(error) + integral_;
  if (freeze_integrator) return torque;

  const AxisSaturation* sat[2] = {&saturation.roll, &saturation.pitch};
  for (int k = 0; k < 2; ++k) {
    double e = error[k];
    if (sat[k]->positive) e = std::min(e, 0.0);
    if (sat[k]->negative) e = std::max(e, 0.0);
    const double next = integral_[k] + i_[k] * e * dt;
    if (std::isfinite(next)) integral_[k] = std::clamp(next, -limit_[k], limit_[k]);
  }
  return torque;
}

}  // namespace rotorguard::control
