// Cascaded multicopter controller (see cascade.hpp).
#include "control/cascade.hpp"

#include <algorithm>
#include <cmath>

namespace rotorguard::control {
namespace {

bool finite(const dynamics::RigidBodyState& s) noexcept {
  return s.position.allFinite() && s.velocity.allFinite() && s.attitude.coeffs().allFinite() &&
         s.angular_velocity.allFinite() && s.attitude.norm() > 0.5;
}

bool finite(const Setpoint& sp) noexcept {
  return sp.position.allFinite() && sp.velocity.allFinite() && sp.acceleration.allFinite() &&
         std::isfinite(sp.yaw);
}

}  // namespace

CascadedController::CascadedController(const dynamics::VehicleParams& vehicle, const ControllerGains& gains)
    : mixer_(vehicle),
      inertia_(vehicle.inertia),
      max_total_thrust_(dynamics::kRotors * mixer_.max_rotor_thrust()),
      gains_(gains),
      position_(vehicle.mass, max_total_thrust_) {
  position_.set_gains(gains_);
  attitude_.set_gains(gains_);
  rate_.set_gains(gains_.roll_rate, gains_.pitch_rate);
}

void CascadedController::set_gains(const ControllerGains& gains) {
  // Integrals are in normalised torque: keep their N m value across a new mapping.
  const Eigen::Vector3d ratio = gains_.torque_unit_angular_accel.cwiseQuotient(gains.torque_unit_angular_accel);
  const Eigen::Vector2d rate_integral = rate_.integral().cwiseProduct(ratio.head<2>());
  const double yaw_integral = attitude_.yaw_integral() * ratio.z();
  gains_ = gains;
  position_.set_gains(gains_);
  attitude_.set_gains(gains_);
  rate_.set_gains(gains_.roll_rate, gains_.pitch_rate);
  rate_.set_integral(rate_integral);
  attitude_.set_yaw_integral(yaw_integral);
}

void CascadedController::reset() noexcept {
  position_.reset();
  attitude_.reset();
  rate_.reset();
  velocity_dot_.reset();
  saturation_ = {};
}

double CascadedController::guard_dt(double dt) noexcept {
  const double guarded = std::isfinite(dt) ? std::clamp(dt, kMinDt, kMaxDt) : kDefaultDt;
  status_.dt_clamped = guarded != dt;
  status_.dt = guarded;
  return guarded;
}

dynamics::MotorCommands CascadedController::idle() noexcept {
  reset();
  status_.idle = true;
  status_.velocity_setpoint.setZero();
  status_.acceleration_setpoint.setZero();
  status_.collective_thrust = 0.0;
  status_.rate_setpoint.setZero();
  status_.torque_normalised.setZero();
  status_.torque.setZero();
  status_.rate_integral.setZero();
  status_.yaw_integral = 0.0;
  status_.velocity_integral.setZero();
  status_.mixer = mixer_.mix(0.0, Eigen::Vector3d::Zero());
  return status_.mixer.command;
}

dynamics::MotorCommands CascadedController::update(const dynamics::RigidBodyState& state,
                                                   const Setpoint& sp, double dt_in) noexcept {
  const double dt = guard_dt(dt_in);
  status_.position_mode = true;
  using dynamics::Phase;
  const bool on_ground = state.phase == Phase::kLanded;
  const bool climb = sp.position.z() < state.position.z() - kTakeoffMargin || sp.velocity.z() < 0.0;
  if (state.phase == Phase::kCrashed || state.phase == Phase::kFinished || (on_ground && !climb) ||
      !finite(state) || !finite(sp)) {
    return idle();
  }
  const Eigen::Vector3d& acc = velocity_dot_.update(state.velocity, dt);
  const PositionControlOutput pos =
      position_.update(state.position, state.velocity, acc, sp, dt, saturation_.thrust, on_ground);
  status_.velocity_setpoint = pos.velocity_setpoint;
  status_.acceleration_setpoint = pos.acceleration_setpoint;
  status_.velocity_integral = position_.integral();
  return inner(state, pos.attitude_setpoint, pos.collective_thrust, dt, on_ground);
}

dynamics::MotorCommands CascadedController::update_attitude(const dynamics::RigidBodyState& state,
                                                            const AttitudeSetpoint& sp, double dt_in) noexcept {
  const double dt = guard_dt(dt_in);
  status_.position_mode = false;
  using dynamics::Phase;
  const bool on_ground = state.phase == Phase::kLanded;
  const bool thrust_ok = std::isfinite(sp.collective_thrust) && sp.attitude.coeffs().allFinite() &&
                         sp.attitude.norm() > 0.5;
  if (state.phase == Phase::kCrashed || state.phase == Phase::kFinished || !finite(state) || !thrust_ok ||
      (on_ground && sp.collective_thrust <= gains_.thrust_min * max_total_thrust_)) {
    return idle();
  }
  status_.velocity_setpoint.setZero();
  status_.acceleration_setpoint.setZero();
  return inner(state, sp.attitude.normalized(), sp.collective_thrust, dt, on_ground);
}

dynamics::MotorCommands CascadedController::inner(const dynamics::RigidBodyState& state,
                                                  const Eigen::Quaterniond& attitude_sp, double collective,
                                                  double dt, bool on_ground) noexcept {
  const Eigen::Vector3d& w = state.angular_velocity;
  const AttitudeOutput att = attitude_.update(state.attitude, attitude_sp, w.z(), dt, saturation_, on_ground);
  const Eigen::Vector2d rp = rate_.update(w.head<2>(), att.rate_setpoint, dt, saturation_, on_ground);
  const Eigen::Vector3d torque_n(rp.x(), rp.y(), att.yaw_torque);
  const Eigen::Vector3d torque =
      torque_n.cwiseProduct(inertia_).cwiseProduct(gains_.torque_unit_angular_accel);

  status_.mixer = mixer_.mix(collective, torque);
  saturation_ = status_.mixer.saturation;

  status_.idle = false;
  status_.attitude_setpoint = attitude_sp;
  status_.collective_thrust = collective;
  status_.tilt_error = att.tilt_error;
  status_.yaw_error = att.yaw_error;
  status_.rate_setpoint << att.rate_setpoint, 0.0;
  status_.torque_normalised = torque_n;
  status_.torque = torque;
  status_.rate_integral = rate_.integral();
  status_.yaw_integral = attitude_.yaw_integral();
  return status_.mixer.command;
}

}  // namespace rotorguard::control
