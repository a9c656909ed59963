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
      base_gains_(gains),
      own_gains_(gains),
      position_(vehicle.mass, max_total_thrust_) {
  for (std::size_t i = 0; i < 4; ++i) rotor_positions_[i] = vehicle.rotors[i].position;
  motor_lag_ = vehicle.motor_tau_up + vehicle.motor_tau_down;
  position_.set_gains(gains_);
  attitude_.set_gains(gains_);
  rate_.set_gains(gains_.roll_rate, gains_.pitch_rate);
}

void CascadedController::set_gains(const ControllerGains& gains) {
  base_gains_ = gains;
  if (reaction_.mode == ReactionMode::kNone) apply_gains(gains);  // else on the release
}

ControllerGains CascadedController::gains_for(ReactionMode mode) const {
  if (mode == ReactionMode::kNone) return base_gains_;
  return mode == ReactionMode::kGentle ? gentle(own_gains_) : own_gains_;
}

ControllerGains CascadedController::gentle(const ControllerGains& g) {
  ControllerGains out = g;
  out.roll_p *= 0.6;
  out.pitch_p *= 0.6;
  for (PidGains* pid : {&out.roll_rate, &out.pitch_rate}) {
    pid->p *= 0.7;
    pid->i *= 0.7;
    pid->d *= 0.7;
  }
  out.max_tilt = std::min(out.max_tilt, 0.3);
  out.max_horizontal_speed = std::min(out.max_horizontal_speed, 2.0);
  return out;
}

void CascadedController::set_reaction(const Reaction& r) {
  if (r == reaction_) return;
  const ReactionMode before = reaction_.mode;
  reaction_ = r;
  std::array<double, 4> e{1.0, 1.0, 1.0, 1.0};
  if (r.rotor >= 1 && r.rotor <= 4) {
    if (r.mode == ReactionMode::kReallocate) e[std::size_t(r.rotor - 1)] = r.effectiveness;
    if (r.mode == ReactionMode::kRotorLost) e[std::size_t(r.rotor - 1)] = 0.0;
  }
  mixer_.set_effectiveness(e);
  if (r.mode != before) apply_gains(gains_for(r.mode));
}

void CascadedController::apply_gains(const ControllerGains& gains) {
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

Eigen::Vector2d CascadedController::relaxed_hover_rates(const Eigen::Vector3d& w, double collective) const noexcept {
  // Spinning on three rotors, the rotor opposite the lost one can carry load
  // only if its torque is balanced, and the spin balances it: a body rate
  // (p, q) beside the spin r makes the gyroscopic torque w x Iw =
  // (q r dI, -p r dI), dI = Izz - Ixx, which balances the thrusts' torque
  // tau at p = -tau_y / (r dI), q = tau_x / (r dI): the thrust axis cones by
  // atan(|p, q| / r), a degree or two (Mueller and D'Andrea's relaxed
  // hover). T_o: what the collective asks beyond the two other rotors at
  // 95%, at most what the spin can balance with the thrust axis coned by
  // kMaxCone (|p, q| / r = T_o l / (r^2 dI), l its arm): while the spin
  // builds up the opposite rotor is held back (the pair's drag spins the
  // body up fastest), once spinning it carries its share, up to 95% of a
  // rotor. From 4 rad/s of spin on: the pair's own torque (an airframe
  // whose front and rear arms differ, as the Iris's do) is then balanced by
  // the spin too, not by holding one of the pair back while the body spins
  // up; from 8 rad/s (the earlier bound), an Iris with 0.1 kg on board that
  // lost a front rotor at 5 m touched down at 1.4 m/s, now 0.7.
  const int lost = mixer_.lost_rotor();
  const double r = w.z();
  const double d_inertia = inertia_.z() - 0.5 * (inertia_.x() + inertia_.y());
  if (lost < 0 || std::abs(r) < 4.0 || !(d_inertia > 0.0)) return Eigen::Vector2d::Zero();
  const Eigen::Vector3d& lost_at = rotor_positions_[std::size_t(lost)];
  int opposite = -1;
  double most = 0.0;
  for (int i = 0; i < 4; ++i) {
    const double along = -rotor_positions_[std::size_t(i)].dot(lost_at);
    if (i != lost && along > most) most = along, opposite = i;
  }
  if (opposite < 0) return Eigen::Vector2d::Zero();
  const double t_max = mixer_.max_rotor_thrust();
  constexpr double kMaxCone = 0.15;  // tan of 8.5 deg
  const double arm = rotor_positions_[std::size_t(opposite)].head<2>().norm();
  const double t_cap = std::min(0.95 * t_max, kMaxCone * r * r * d_inertia / arm);
  const double t_o = std::clamp(collective - 2.0 * 0.95 * t_max, 0.0, t_cap);
  // The torque of the thrusts planned: T_o on the opposite rotor, the rest
  // shared by the other two (a real airframe's arms differ: their torques
  // do not cancel either, and the spin balances them too).
  const double t_pair = std::clamp(0.5 * (collective - t_o), 0.0, t_max);
  double tau_x = 0.0, tau_y = 0.0;
  for (int i = 0; i < 4; ++i) {
    if (i == lost) continue;
    const double t = i == opposite ? t_o : t_pair;
    tau_x += -rotor_positions_[std::size_t(i)].y() * t;
    tau_y += rotor_positions_[std::size_t(i)].x() * t;
  }
  return {-tau_y / (r * d_inertia), tau_x / (r * d_inertia)};
}

dynamics::MotorCommands CascadedController::inner(const dynamics::RigidBodyState& state,
                                                  const Eigen::Quaterniond& attitude_sp, double collective,
                                                  double dt, bool on_ground) noexcept {
  const Eigen::Vector3d& w = state.angular_velocity;
  const AttitudeOutput att = attitude_.update(state.attitude, attitude_sp, w.z(), dt, saturation_, on_ground);
  Eigen::Vector2d rate_sp = att.rate_setpoint;
  if (reaction_.mode == ReactionMode::kRotorLost) rate_sp += relaxed_hover_rates(w, collective);
  const Eigen::Vector2d rp = rate_.update(w.head<2>(), rate_sp, dt, saturation_, on_ground);
  const Eigen::Vector3d torque_n(rp.x(), rp.y(), att.yaw_torque);
  Eigen::Vector3d torque = torque_n.cwiseProduct(inertia_).cwiseProduct(gains_.torque_unit_angular_accel);
  if (reaction_.mode != ReactionMode::kNone) {
    // A weak or lost rotor gives up yaw and the vehicle spins. The gyroscopic
    // torque w x Iw couples roll and pitch at the spin rate: fed forward, the
    // loops see a plain body. And a torque asked now acts a lag later, when
    // the body has turned on: asked that much earlier in the turn, it acts
    // where it was meant to. In the spinning body a torque fixed in the
    // world turns at the spin rate r, and the motors, a first-order lag,
    // shift it by atan(r tau) (never a quarter turn or more, where r tau
    // grows without bound), tau the motors' up and down time constants
    // together, three quarters of them (a large swing, up and down); and the
    // loop's own delay, two control periods, by r 2 dt. Tuned on three
    // airframes from 5 and 10 m, the detection 30 and 110 ms late: r tau
    // with all of the two constants (the earlier form) tipped the 2.76 kg
    // quad over (its 57 ms at 20 rad/s: 65 deg, where this gives 49),
    // and no lead at all tips every vehicle over.
    torque.head<2>() += w.cross(inertia_.cwiseProduct(w)).head<2>();
    const double turn = -(std::atan(w.z() * kLagShare * motor_lag_) + w.z() * 2.0 * dt);
    const double c = std::cos(turn), sn = std::sin(turn);
    const double x = torque.x(), y = torque.y();
    torque.x() = c * x - sn * y;
    torque.y() = sn * x + c * y;
  }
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
