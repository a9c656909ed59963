// Attitude loops of the paper's cascade (section 3.2, Table 1 rows 1, 3 and 5):
//  - tilt: a P loop on the reduced-attitude quaternion error (PX4 AttitudeControl
//    without yaw): the shortest rotation taking the current thrust axis to the
//    desired one, as 2*imag(q_e) in body FRD, times (roll_p, pitch_p) gives the
//    roll/pitch rate setpoint [rad/s]; tilt is never traded for heading.
//  - yaw: the paper's PID from yaw angle to normalised yaw torque (gains.hpp):
//        torque_n = Kp*e + Ki*int(e) - Kd*r,   e = wrap(yaw_sp - yaw) in [-pi, pi]
//    with r the body yaw rate (derivative on the measurement, so a heading step
//    does not kick). The integral is stored in output units (bumpless gain switch)
//    and stops on the side the mixer reports saturated.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "control/gains.hpp"
#include "control/mixer.hpp"
#include "dynamics/state.hpp"

namespace rotorguard::control {

// Wraps an angle to [-pi, pi] [rad].
[[nodiscard]] double wrap_pi(double angle) noexcept;
// Heading of a body FRD -> NED attitude (ZYX Euler yaw) [rad]: the physics' own.
using dynamics::yaw_of;
// Tilt error 2*imag(q_e) in body FRD: the rotation that takes the body z axis of
// `attitude` onto that of `setpoint`; its z component is zero. |e| = 2 sin(angle/2).
[[nodiscard]] Eigen::Vector3d tilt_error(const Eigen::Quaterniond& attitude,
                                         const Eigen::Quaterniond& setpoint) noexcept;

struct AttitudeOutput {
  Eigen::Vector2d rate_setpoint{0, 0};  // body (p, q) setpoint [rad/s]
  double yaw_torque = 0.0;              // normalised yaw torque
  double yaw_error = 0.0;               // wrapped [rad]
  Eigen::Vector3d tilt_error{0, 0, 0};  // body FRD [rad, small-angle]
};

class AttitudeControl {
 public:
  void set_gains(const ControllerGains& gains) noexcept;

  // attitude, setpoint: body FRD -> NED; yaw_rate: body z rate [rad/s]; dt [s] > 0;
  // saturation: the mixer's flags from the previous step.
  [[nodiscard]] AttitudeOutput update(const Eigen::Quaterniond& attitude, const Eigen::Quaterniond& setpoint,
                                      double yaw_rate, double dt, const MixerSaturation& saturation,
                                      bool freeze_integrator) noexcept;

  void reset() noexcept { yaw_integral_ = 0.0; }
  double yaw_integral() const noexcept { return yaw_integral_; }  // [normalised torque]
  void set_yaw_integral(double value) noexcept;

 private:
  Eigen::Vector2d tilt_p_{0, 0};
  double max_rate_ = 0.0;
  PidGains yaw_{};
  double yaw_integral_ = 0.0;
};

}  // namespace rotorguard::control
