// Tilt P loop and the paper's yaw PID (see attitude_control.hpp).
#include "control/attitude_control.hpp"

#include <algorithm>
#include <cmath>

namespace rotorguard::control {
namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

double wrap_pi(double angle) noexcept {
  if (!std::isfinite(angle)) return 0.0;
  constexpr double kTwoPi = 2.0 * kPi;
  double a = std::fmod(angle + kPi, kTwoPi);
  if (a < 0.0) a += kTwoPi;
  return a - kPi;
}

Eigen::Vector3d tilt_error(const Eigen::Quaterniond& attitude, const Eigen::Quaterniond& setpoint) noexcept {
  const Eigen::Matrix3d r = attitude.normalized().toRotationMatrix();
  const Eigen::Vector3d z = r.col(2);                                       // body z in NED
  const Eigen::Vector3d z_sp = setpoint.normalized().toRotationMatrix().col(2);
  const double c = z.dot(z_sp);
  // Upside down relative to the setpoint: the axis is undefined; roll out (180 deg).
  if (1.0 + c < 1e-9) return {2.0, 0.0, 0.0};
  // Shortest rotation z -> z_sp as a quaternion: w = cos(a/2), v = (z x z_sp)/(2w).
  const double w = std::sqrt(0.5 * (1.0 + c));
  const Eigen::Vector3d v_world = z.cross(z_sp) / (2.0 * w);
  Eigen::Vector3d e = 2.0 * (r.transpose() * v_world);
  e.z() = 0.0;  // exactly: the axis is perpendicular to the body z axis
  return e;
}

void AttitudeControl::set_gains(const ControllerGains& g) noexcept {
  tilt_p_ = {g.roll_p, g.pitch_p};
  max_rate_ = g.max_roll_pitch_rate;
  yaw_ = g.yaw;
  set_yaw_integral(yaw_integral_);
}

void AttitudeControl::set_yaw_integral(double value) noexcept {
  yaw_integral_ = std::clamp(value, -yaw_.integrator_limit, yaw_.integrator_limit);
}

AttitudeOutput AttitudeControl::update(const Eigen::Quaterniond& attitude, const Eigen::Quaterniond& setpoint,
                                       double yaw_rate, double dt, const MixerSaturation& saturation,
                                       bool freeze_integrator) noexcept {
  AttitudeOutput out;
  out.tilt_error = tilt_error(attitude, setpoint);
  for (int k = 0; k < 2; ++k) {
    out.rate_setpoint[k] = std::clamp(tilt_p_[k] * out.tilt_error[k], -max_rate_, max_rate_);
  }

  const double e = wrap_pi(yaw_of(setpoint) - yaw_of(attitude));
  out.yaw_error = e;
  out.yaw_torque = yaw_.p * e + yaw_integral_ - yaw_.d * yaw_rate;
  if (!freeze_integrator) {
    double ei = e;
    if (saturation.yaw.positive) ei = std::min(ei, 0.0);
    if (saturation.yaw.negative) ei = std::max(ei, 0.0);
    const double next = yaw_integral_ + yaw_.i * ei * dt;
    if (std::isfinite(next)) set_yaw_integral(next);
  }
  return out;
}

}  // namespace rotorguard::control
