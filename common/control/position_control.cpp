// Position/velocity loops (see position_control.hpp; PX4 PositionControl, ControlMath).
#include "control/position_control.hpp"

#include <algorithm>
#include <cmath>

#include "dynamics/vehicle.hpp"

namespace rotorguard::control {
namespace {

using dynamics::kGravity;

// PX4 ControlMath::constrainXY: v0 + v1 limited to norm max, keeping v0 (the
// position-error part) first and as much of v1 (the feed-forward) as fits.
Eigen::Vector2d constrain_xy(const Eigen::Vector2d& v0, const Eigen::Vector2d& v1, double max) noexcept {
  if ((v0 + v1).norm() <= max) return v0 + v1;
  if (v0.norm() >= max) return v0.normalized() * max;
  const double a = v1.squaredNorm();
  if (a < 1e-12) return v0;
  const double b = 2.0 * v0.dot(v1);
  const double c = v0.squaredNorm() - max * max;  // < 0 here
  const double s = (-b + std::sqrt(b * b - 4.0 * a * c)) / (2.0 * a);
  return v0 + s * v1;
}

}  // namespace

Eigen::Quaterniond attitude_from_thrust(const Eigen::Vector3d& body_z_in, double yaw) noexcept {
  const Eigen::Vector3d body_z = body_z_in.norm() > 1e-9 ? body_z_in.normalized() : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d y_c(-std::sin(yaw), std::cos(yaw), 0.0);
  Eigen::Vector3d body_x = y_c.cross(body_z);
  if (body_z.z() < 0.0) body_x = -body_x;  // upside down: keep the nose on the heading
  if (body_x.norm() < 1e-9) body_x = Eigen::Vector3d::UnitZ();  // thrust horizontal, along y_c
  body_x.normalize();
  Eigen::Matrix3d r;
  r.col(0) = body_x;
  r.col(1) = body_z.cross(body_x);
  r.col(2) = body_z;
  return Eigen::Quaterniond(r).normalized();
}

const Eigen::Vector3d& VelocityDerivative::update(const Eigen::Vector3d& velocity, double dt) noexcept {
  if (!primed_ || !(dt > 0.0)) {
    primed_ = true;
    last_ = velocity;
    return value_;
  }
  const Eigen::Vector3d raw = (velocity - last_) / dt;
  last_ = velocity;
  value_ += (raw - value_) * (dt / (tau_ + dt));
  return value_;
}

PositionControl::PositionControl(double mass, double max_total_thrust) noexcept
    : mass_(mass), max_total_thrust_(max_total_thrust) {}

void PositionControl::set_gains(const ControllerGains& gains) noexcept {
  g_.horizontal_position_p = gains.horizontal_position_p;
  g_.vertical_position_p = gains.vertical_position_p;
  g_.horizontal_velocity = gains.horizontal_velocity;
  g_.vertical_velocity = gains.vertical_velocity;
  g_.max_horizontal_speed = gains.max_horizontal_speed;
  g_.max_speed_up = gains.max_speed_up;
  g_.max_speed_down = gains.max_speed_down;
  g_.max_tilt = gains.max_tilt;
  g_.thrust_min = gains.thrust_min;
  g_.thrust_max = gains.thrust_max;
  clamp_integral();
}

void PositionControl::clamp_integral() noexcept {
  const double lxy = g_.horizontal_velocity.integrator_limit;
  const double nxy = integral_.head<2>().norm();
  if (nxy > lxy) integral_.head<2>() *= lxy / nxy;
  const double lz = g_.vertical_velocity.integrator_limit;
  integral_.z() = std::clamp(integral_.z(), -lz, lz);
}

Eigen::Vector3d PositionControl::velocity_setpoint(const Eigen::Vector3d& position,
                                                   const Setpoint& sp) const noexcept {
  const Eigen::Vector3d error = sp.position - position;
  const Eigen::Vector3d from_position(g_.horizontal_position_p * error.x(),
                                      g_.horizontal_position_p * error.y(),
                                      g_.vertical_position_p * error.z());
  Eigen::Vector3d v;
  v.head<2>() = constrain_xy(from_position.head<2>(), sp.velocity.head<2>(), g_.max_horizontal_speed);
  v.z() = std::clamp(from_position.z() + sp.velocity.z(), -g_.max_speed_up, g_.max_speed_down);
  return v;
}

PositionControlOutput PositionControl::update(const Eigen::Vector3d& position, const Eigen::Vector3d& velocity,
                                              const Eigen::Vector3d& velocity_dot, const Setpoint& sp,
                                              double dt, const AxisSaturation& thrust_saturation,
                                              bool freeze_integrator) noexcept {
  PositionControlOutput out;
  out.velocity_setpoint = velocity_setpoint(position, sp);
  const Eigen::Vector3d error = out.velocity_setpoint - velocity;

  const PidGains& h = g_.horizontal_velocity;
  const PidGains& v = g_.vertical_velocity;
  const Eigen::Vector3d kp(h.p, h.p, v.p);
  const Eigen::Vector3d kd(h.d, h.d, v.d);
  const Eigen::Vector3d acc = sp.acceleration + kp.cwiseProduct(error) + integral_ - kd.cwiseProduct(velocity_dot);
  out.acceleration_setpoint = acc;

  Eigen::Vector3d body_z = Eigen::Vector3d(-acc.x(), -acc.y(), kGravity).normalized();
  const double tilt = std::acos(std::clamp(body_z.z(), -1.0, 1.0));
  if (tilt > g_.max_tilt) {
    const Eigen::Vector2d dir = body_z.head<2>().normalized();
    body_z << std::sin(g_.max_tilt) * dir, std::cos(g_.max_tilt);
  }
  const double vertical = mass_ * (kGravity - acc.z());  // upward force needed [N]
  out.collective_thrust = std::clamp(vertical / body_z.z(), g_.thrust_min * max_total_thrust_,
                                     g_.thrust_max * max_total_thrust_);
  out.thrust = -out.collective_thrust * body_z;
  out.attitude_setpoint = attitude_from_thrust(body_z, sp.yaw);

  if (!freeze_integrator) integrate(error, acc, out, dt, thrust_saturation);
  return out;
}

void PositionControl::integrate(Eigen::Vector3d error, const Eigen::Vector3d& acc,
                                const PositionControlOutput& out, double dt,
                                const AxisSaturation& thrust_saturation) noexcept {
  // Vertical (NED: error.z > 0 asks for less thrust).
  const double c = out.collective_thrust;
  const bool at_min = c <= g_.thrust_min * max_total_thrust_ * (1.0 + 1e-12) || thrust_saturation.negative;
  const bool at_max = c >= g_.thrust_max * max_total_thrust_ * (1.0 - 1e-12) || thrust_saturation.positive;
  if ((at_min && error.z() > 0.0) || (at_max && error.z() < 0.0)) error.z() = 0.0;

  // Horizontal tracking anti-windup (PX4): when tilt or thrust limits cut the
  // horizontal acceleration, feed the shortfall back so the integral unwinds.
  const Eigen::Vector2d produced = out.thrust.head<2>() / mass_;
  const Eigen::Vector2d wanted = acc.head<2>();
  if (wanted.squaredNorm() > produced.squaredNorm() && g_.horizontal_velocity.p > 0.0) {
    error.head<2>() -= (2.0 / g_.horizontal_velocity.p) * (wanted - produced);
  }

  const Eigen::Vector3d ki(g_.horizontal_velocity.i, g_.horizontal_velocity.i, g_.vertical_velocity.i);
  const Eigen::Vector3d next = integral_ + ki.cwiseProduct(error) * dt;
  if (next.allFinite()) integral_ = next;
  clamp_integral();
}

}  // namespace rotorguard::control
