// Quadrotor control allocation (see mixer.hpp; PX4 ControlAllocationSequentialDesaturation,
// airmode disabled).
#include "control/mixer.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace rotorguard::control {
namespace {

// Feasibility slack [N]: rounding of B^-1 products on ~10 N thrusts.
constexpr double kSlack = 1e-9;
// Bisection steps for the roll/pitch scale: 2^-40 of the demanded torque.
constexpr int kBisection = 40;

AxisSaturation flag(double unallocated, double tolerance) noexcept {
  return {unallocated > tolerance, unallocated < -tolerance};
}

}  // namespace

QuadMixer::QuadMixer(const dynamics::VehicleParams& v)
    : max_thrust_(v.thrust_constant * v.max_rotor_speed * v.max_rotor_speed) {
  for (int i = 0; i < dynamics::kRotors; ++i) {
    const auto& r = v.rotors[static_cast<std::size_t>(i)];
    allocation_(kRoll, i) = -r.position.y();
    allocation_(kPitch, i) = r.position.x();
    allocation_(kYaw, i) = r.direction * v.moment_constant;
    allocation_(kThrust, i) = 1.0;
  }
  const Eigen::FullPivLU<Eigen::Matrix4d> lu(allocation_);
  if (lu.rank() < 4) {
    throw std::invalid_argument("QuadMixer: rotor geometry gives a singular allocation matrix");
  }
  if (!(max_thrust_ > 0.0)) throw std::invalid_argument("QuadMixer: max rotor thrust must be > 0");
  inverse_ = lu.inverse();
  for (int i = 0; i < 4; ++i) {
    if (!(inverse_(i, kThrust) > 0.0)) {
      throw std::invalid_argument("QuadMixer: a rotor does not share the collective thrust");
    }
  }
}

Eigen::Vector4d QuadMixer::wrench(const std::array<double, 4>& t) const noexcept {
  return allocation_ * Eigen::Vector4d(t[0], t[1], t[2], t[3]);
}

bool QuadMixer::fit_with_thrust_reduction(const Eigen::Vector4d& t, double& shift) const noexcept {
  double hi = 0.0;  // shifts are reduce-only (airmode off): s <= 0
  double lo = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) {
    const double c = inverse_(i, kThrust);  // > 0 (checked at construction)
    hi = std::min(hi, (max_thrust_ - t[i]) / c);
    lo = std::max(lo, -t[i] / c);
  }
  shift = hi;
  return lo <= hi + kSlack;
}

MixerOutput QuadMixer::mix(double thrust, const Eigen::Vector3d& torque) const noexcept {
  const double collective = std::isfinite(thrust) ? std::max(thrust, 0.0) : 0.0;
  const Eigen::Vector3d tau = torque.allFinite() ? torque : Eigen::Vector3d::Zero();

  const Eigen::Vector4d base = inverse_.col(kThrust) * collective;
  const Eigen::Vector4d roll_pitch = inverse_.col(kRoll) * tau.x() + inverse_.col(kPitch) * tau.y();
  const Eigen::Vector4d yaw = inverse_.col(kYaw) * tau.z();

  // 1. Roll/pitch at full scale with thrust reduced as needed; else the largest
  //    scale that fits (the feasible scales form an interval containing 0).
  double shift = 0.0;
  double scale = 1.0;
  if (!fit_with_thrust_reduction(base + roll_pitch, shift)) {
    double ok = 0.0;
    double bad = 1.0;
    for (int k = 0; k < kBisection; ++k) {
      const double mid = 0.5 * (ok + bad);
      double s = 0.0;
      (fit_with_thrust_reduction(base + mid * roll_pitch, s) ? ok : bad) = mid;
    }
    scale = ok;
    fit_with_thrust_reduction(base + scale * roll_pitch, shift);
  }
  const Eigen::Vector4d t_rp = base + scale * roll_pitch + shift * inverse_.col(kThrust);

  // 2. As much yaw as fits without touching roll, pitch or thrust.
  double yaw_scale = 1.0;
  for (int i = 0; i < 4; ++i) {
    if (yaw[i] > 0.0) yaw_scale = std::min(yaw_scale, (max_thrust_ - t_rp[i]) / yaw[i]);
    if (yaw[i] < 0.0) yaw_scale = std::min(yaw_scale, -t_rp[i] / yaw[i]);
  }
  yaw_scale = std::max(yaw_scale, 0.0);

  MixerOutput out;
  for (int i = 0; i < 4; ++i) {
    const double t = std::clamp(t_rp[i] + yaw_scale * yaw[i], 0.0, max_thrust_);
    out.rotor_thrust[static_cast<std::size_t>(i)] = t;
    // Rotor speed u*wmax gives thrust k*(u*wmax)^2 = t: the command linearises thrust.
    out.command[static_cast<std::size_t>(i)] = std::sqrt(t / max_thrust_);
  }
  out.wrench_achieved = wrench(out.rotor_thrust);

  const Eigen::Vector4d demanded(tau.x(), tau.y(), tau.z(), thrust);
  const Eigen::Vector4d unallocated = demanded - out.wrench_achieved;
  const double tol_torque = 1e-6 * (1.0 + tau.cwiseAbs().maxCoeff());  // [N m]
  const double tol_thrust = 1e-6 * (1.0 + std::abs(collective));       // [N]
  out.saturation.roll = flag(unallocated[kRoll], tol_torque);
  out.saturation.pitch = flag(unallocated[kPitch], tol_torque);
  out.saturation.yaw = flag(unallocated[kYaw], tol_torque);
  out.saturation.thrust = flag(std::isfinite(thrust) ? unallocated[kThrust] : 0.0, tol_thrust);
  return out;
}

}  // namespace rotorguard::control
