// Inner PI loops on body roll and pitch rate (paper section 3.2, Table 1 rows 2
// and 4), PX4 RateControl style: output in normalised torque (gains.hpp), the
// integral term kept in output units so gain switches are bumpless.
//
// Anti-windup: no integration towards a side the mixer reported saturated, the
// integral term clamped to the gain set's limit, and no integration at all while
// the caller freezes it (on the ground, where contact forces hold the attitude).
// Yaw has no rate loop: the paper's yaw PID acts on the yaw angle (attitude_control.hpp).
#pragma once

#include <Eigen/Core>

#include "control/gains.hpp"
#include "control/mixer.hpp"

namespace rotorguard::control {

class RateControl {
 public:
  void set_gains(const PidGains& roll, const PidGains& pitch) noexcept;

  // rate, rate_setpoint: body (p, q) [rad/s]; dt [s] > 0; saturation: the
  // mixer's flags from the previous step. Returns normalised (roll, pitch) torque.
  [[nodiscard]] Eigen::Vector2d update(const Eigen::Vector2d& rate, const Eigen::Vector2d& rate_setpoint,
                                       double dt, const MixerSaturation& saturation,
                                       bool freeze_integrator) noexcept;

  void reset() noexcept { integral_.setZero(); }
  // Integral term [normalised torque], e.g. to rescale it when the unit mapping changes.
  const Eigen::Vector2d& integral() const noexcept { return integral_; }
  void set_integral(const Eigen::Vector2d& integral) noexcept;

 private:
  Eigen::Vector2d p_{0, 0};
  Eigen::Vector2d i_{0, 0};
  Eigen::Vector2d limit_{0, 0};
  Eigen::Vector2d integral_{0, 0};
};

}  // namespace rotorguard::control
