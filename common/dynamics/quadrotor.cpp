#include "dynamics/quadrotor.hpp"

#include <algorithm>
#include <cmath>

namespace rotorguard::dynamics {

QuadrotorModel::QuadrotorModel(const VehicleParams& params, ImbalanceModel imbalance)
    : p_(params), hover_speed_(std::sqrt(params.hover_thrust_per_rotor() / params.thrust_constant)),
      imbalance_(imbalance) {
  inertia_inv_ = p_.inertia.cwiseInverse();
  for (int i = 0; i < kRotors; ++i) {
    const Eigen::Vector3d& r = p_.rotors[i].position;
    // Thrust (0, 0, -T) at r gives r x F = (-r_y T, r_x T, 0); the rotor's drag
    // reaction is dir * km * T about body z.
    torque_per_thrust_.col(i) << -r.y(), r.x(), p_.rotors[i].direction * p_.moment_constant;
  }
}

double QuadrotorModel::total_thrust(const double* y) const noexcept {
  double t = 0;
  for (int i = 0; i < kRotors; ++i) {
    const double w = std::max(0.0, y[idx::kRotor + i]);
    t += p_.thrust_constant * w * w;
  }
  return t;
}

Eigen::Vector3d QuadrotorModel::rotor_torque(const double* w) const noexcept {
  Eigen::Vector4d thrust;
  for (int i = 0; i < kRotors; ++i) {
    const double wi = std::max(0.0, w[i]);
    thrust[i] = p_.thrust_constant * wi * wi;
  }
  return torque_per_thrust_ * thrust;
}

Eigen::Vector4d QuadrotorModel::rotor_thrusts(double t, const double* y, const QuadrotorInputs& in,
                                              Eigen::Vector4d* vibration) const noexcept {
  Eigen::Vector4d thrust;
  for (int i = 0; i < kRotors; ++i) {
    const double w = std::max(0.0, y[idx::kRotor + i]);
    thrust[i] = p_.thrust_constant * w * w;
    double ripple = 0, vib = 0;
    if (in.faults) {
      in.faults->imbalance(i, t, ripple, vib);
      thrust[i] *= in.faults->effectiveness(i, t) * (1.0 + ripple * std::sin(y[idx::kAngle + i]));
    }
    if (vibration) (*vibration)[i] = vib;
  }
  return thrust;
}

void QuadrotorModel::derivatives(double t, const double* y, const QuadrotorInputs& in, double* ydot,
                                 Eigen::Vector3d* accel_world) const noexcept {
  for (int i = 0; i < kRotors; ++i) ydot[idx::kAngle + i] = std::max(0.0, y[idx::kRotor + i]);
  // Motors: first-order lag towards command * max speed, faster up than down.
  for (int i = 0; i < kRotors; ++i) {
    const double target = std::clamp(in.command[i], 0.0, 1.0) * p_.max_rotor_speed;
    const double w = y[idx::kRotor + i];
    const double tau = target > w ? p_.motor_tau_up : p_.motor_tau_down;
    ydot[idx::kRotor + i] = (target - w) / tau;
  }

  if (in.pinned_to_ground) {
    std::fill(ydot, ydot + idx::kRotor, 0.0);  // rotor speeds and angles still evolve
    if (accel_world) accel_world->setZero();
    return;
  }

  const Eigen::Map<const Eigen::Vector3d> v(y + idx::kVel);
  const Eigen::Quaterniond q(y[idx::kQuat], y[idx::kQuat + 1], y[idx::kQuat + 2], y[idx::kQuat + 3]);
  const Eigen::Map<const Eigen::Vector3d> omega(y + idx::kRate);
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();  // body -> world

  const Eigen::Vector3d v_body = R.transpose() * (v - in.wind);  // airspeed in body axes
  Eigen::Vector4d vibration;
  const Eigen::Vector4d thrust = rotor_thrusts(t, y, in, &vibration);
  Eigen::Vector3d f_body(0, 0, -thrust.sum());
  f_body -= p_.linear_drag.cwiseProduct(v_body);
  Eigen::Vector3d torque = torque_per_thrust_ * thrust;
  // Propeller imbalance: a force in the rotor plane turning with the propeller
  // (its sense is the rotor's), growing with the square of its speed, applied
  // at the hub. Every propeller has its residual imbalance; a damaged one adds
  // the fault's, a quarter turn further round the hub.
  for (int i = 0; i < kRotors; ++i) {
    const double residual = imbalance_ == ImbalanceModel::kResolved ? p_.rotors[i].imbalance : 0.0;
    if (vibration[i] == 0 && residual == 0) continue;
    const double w = std::max(0.0, y[idx::kRotor + i]) / hover_speed_;
    const double a = p_.rotors[i].direction * y[idx::kAngle + i];
    const double c = std::cos(a), s = std::sin(a);
    const Eigen::Vector3d f =
        w * w * Eigen::Vector3d(residual * c - vibration[i] * s, residual * s + vibration[i] * c, 0.0);
    f_body += f;
    torque += p_.rotors[i].position.cross(f);
  }
  const Eigen::Vector3d accel =
      Eigen::Vector3d(0, 0, kGravity) + (R * f_body + in.external_force) / p_.mass;

  torque -= p_.angular_drag.cwiseProduct(omega.cwiseProduct(omega.cwiseAbs()));
  const Eigen::Vector3d i_omega = p_.inertia.cwiseProduct(omega);
  const Eigen::Vector3d omega_dot = inertia_inv_.cwiseProduct(torque - omega.cross(i_omega));

  // q' = 1/2 q (x) (0, omega) + lambda (1 - |q|^2) q
  const double norm_err = kQuatNormGain * (1.0 - q.squaredNorm());
  const double qw = q.w(), qx = q.x(), qy = q.y(), qz = q.z();
  const double p = omega.x(), r = omega.z(), qq = omega.y();
  ydot[idx::kQuat + 0] = 0.5 * (-qx * p - qy * qq - qz * r) + norm_err * qw;
  ydot[idx::kQuat + 1] = 0.5 * (qw * p + qy * r - qz * qq) + norm_err * qx;
  ydot[idx::kQuat + 2] = 0.5 * (qw * qq - qx * r + qz * p) + norm_err * qy;
  ydot[idx::kQuat + 3] = 0.5 * (qw * r + qx * qq - qy * p) + norm_err * qz;

  for (int k = 0; k < 3; ++k) {
    ydot[idx::kPos + k] = v[k];
    ydot[idx::kVel + k] = accel[k];
    ydot[idx::kRate + k] = omega_dot[k];
  }
  if (accel_world) *accel_world = accel;
}

void QuadrotorModel::imbalance_response(const double* y, Eigen::Vector3d& rates,
                                        Eigen::Vector3d& specific_force) const noexcept {
  rates.setZero();
  specific_force.setZero();
  if (imbalance_ != ImbalanceModel::kClosedForm) return;
  Eigen::Vector3d torque_integral(0, 0, 0);
  for (int i = 0; i < kRotors; ++i) {
    const double residual = p_.rotors[i].imbalance;
    const double w = std::max(0.0, y[idx::kRotor + i]);
    if (residual == 0 || w == 0) continue;
    // f = (w/wh)^2 R (cos a, sin a, 0) with a = dir * angle, a' = dir * w:
    // its integral over time at constant w is (w/wh)^2 R (sin a, -cos a, 0) / (dir w).
    const double dir = p_.rotors[i].direction;
    const double a = dir * y[idx::kAngle + i];
    const double c = std::cos(a), s = std::sin(a);
    const double scale = w / hover_speed_;
    const Eigen::Vector3d f = scale * scale * residual * Eigen::Vector3d(c, s, 0.0);
    const Eigen::Vector3d f_integral = (residual * w / (hover_speed_ * hover_speed_ * dir)) * Eigen::Vector3d(s, -c, 0.0);
    specific_force += f;
    torque_integral += p_.rotors[i].position.cross(f_integral);
  }
  specific_force /= p_.mass;
  rates = inertia_inv_.cwiseProduct(torque_integral);
}

void QuadrotorModel::pack(const RigidBodyState& s, double* y) noexcept {
  for (int k = 0; k < 3; ++k) {
    y[idx::kPos + k] = s.position[k];
    y[idx::kVel + k] = s.velocity[k];
    y[idx::kRate + k] = s.angular_velocity[k];
  }
  y[idx::kQuat + 0] = s.attitude.w();
  y[idx::kQuat + 1] = s.attitude.x();
  y[idx::kQuat + 2] = s.attitude.y();
  y[idx::kQuat + 3] = s.attitude.z();
  for (int i = 0; i < kRotors; ++i) {
    y[idx::kRotor + i] = s.rotor_speed[i];
    y[idx::kAngle + i] = s.rotor_angle[i];
  }
}

void QuadrotorModel::unpack(const double* y, RigidBodyState& s) noexcept {
  for (int k = 0; k < 3; ++k) {
    s.position[k] = y[idx::kPos + k];
    s.velocity[k] = y[idx::kVel + k];
    s.angular_velocity[k] = y[idx::kRate + k];
  }
  s.attitude = Eigen::Quaterniond(y[idx::kQuat], y[idx::kQuat + 1], y[idx::kQuat + 2], y[idx::kQuat + 3]);
  for (int i = 0; i < kRotors; ++i) {
    s.rotor_speed[i] = y[idx::kRotor + i];
    s.rotor_angle[i] = y[idx::kAngle + i];
  }
}

}  // namespace rotorguard::dynamics
