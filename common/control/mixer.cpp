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
    nominal_(kRoll, i) = -r.position.y();
    nominal_(kPitch, i) = r.position.x();
    nominal_(kYaw, i) = r.direction * v.moment_constant;
    nominal_(kThrust, i) = 1.0;
  }
  double arm = 0.0;
  for (const auto& r : v.rotors) arm += 0.25 * r.position.head<2>().norm();
  torque_weight_ = kTorqueWeight / (arm * arm);
  allocation_ = nominal_;
  const Eigen::FullPivLU<Eigen::Matrix4d> lu(allocation_);
  if (lu.rank() < 4) {
    throw std::invalid_argument("QuadMixer: rotor geometry gives a singular allocation matrix");
  }
  if (!(max_thrust_ > 0.0)) throw std::invalid_argument("QuadMixer: max rotor thrust must be > 0");
  inverse_ = lu.inverse();
  nominal_inverse_ = inverse_;
  for (int i = 0; i < 4; ++i) {
    if (!(inverse_(i, kThrust) > 0.0)) {
      throw std::invalid_argument("QuadMixer: a rotor does not share the collective thrust");
    }
  }
}

void QuadMixer::set_effectiveness(const std::array<double, 4>& e) noexcept {
  for (std::size_t i = 0; i < 4; ++i) effectiveness_[i] = std::isnan(e[i]) ? 1.0 : std::clamp(e[i], 0.0, 1.0);
  lost_ = -1;
  for (int i = 0; i < 4; ++i) {
    const double ei = effectiveness_[std::size_t(i)];
    if (ei < kLostBelow && (lost_ < 0 || ei < effectiveness_[std::size_t(lost_)])) lost_ = i;
  }
  tolerant_ = false;
  for (int i = 0; i < 4; ++i) {
    if (i != lost_) effectiveness_[std::size_t(i)] = std::max(effectiveness_[std::size_t(i)], kLostBelow);
    tolerant_ = tolerant_ || effectiveness_[std::size_t(i)] < 1.0;
  }
  rebuild();
}

void QuadMixer::rebuild() noexcept {
  if (!tolerant_) {  // every rotor nominal: exactly the allocator of construction
    allocation_ = nominal_;
    inverse_ = nominal_inverse_;
    return;
  }
  for (int i = 0; i < 4; ++i) allocation_.col(i) = nominal_.col(i) * effectiveness_[std::size_t(i)];
  if (lost_ < 0) {
    // Every effectiveness >= kLostBelow and the nominal B invertible: B diag(e) is.
    inverse_ = allocation_.inverse();
    return;
  }
  // Three rotors for roll, pitch and thrust; yaw given up.
  Eigen::Matrix3d b3;
  int col[3], n = 0;
  for (int i = 0; i < 4; ++i) {
    if (i != lost_) col[n++] = i;
  }
  const int rows[3] = {kRoll, kPitch, kThrust};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) b3(r, c) = allocation_(rows[r], col[c]);
  }
  const Eigen::Matrix3d inv3 = b3.inverse();
  inverse_.setZero();
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) inverse_(col[c], rows[r]) = inv3(c, r);
  }
}

Eigen::Vector4d QuadMixer::wrench(const std::array<double, 4>& t) const noexcept {
  return allocation_ * Eigen::Vector4d(t[0], t[1], t[2], t[3]);
}

bool QuadMixer::fit_with_thrust_reduction(const Eigen::Vector4d& t, double& shift) const noexcept {
  double hi = 0.0;  // shifts are reduce-only (airmode off): s <= 0
  double lo = -std::numeric_limits<double>::infinity();
  bool ok = true;
  for (int i = 0; i < 4; ++i) {
    if (i == lost_) continue;
    // Rotor i stays in [0, T_max] at t_i + s c_i. Healthy rotors all have
    // c_i > 0 (checked at construction); around a lost rotor its opposite's
    // share of the collective is about 0 and can be of either sign.
    const double c = inverse_(i, kThrust);
    if (std::abs(c) < 1e-12) {
      ok = ok && t[i] >= -kSlack && t[i] <= max_thrust_ + kSlack;
      continue;
    }
    const double a = -t[i] / c, b = (max_thrust_ - t[i]) / c;
    lo = std::max(lo, std::min(a, b));
    hi = std::min(hi, std::max(a, b));
  }
  shift = hi;
  return ok && lo <= hi + kSlack;
}

namespace {
// Solves the n x n (n <= 4) symmetric positive definite system h x = g in
// place by Gaussian elimination with partial pivoting; false if singular.
// Written out: Eigen's dynamic-size solvers allocate, and this runs per step.
bool solve_small(double h[4][4], double g[4], int n) noexcept {
  for (int c = 0; c < n; ++c) {
    int p = c;
    for (int r = c + 1; r < n; ++r) {
      if (std::abs(h[r][c]) > std::abs(h[p][c])) p = r;
    }
    if (std::abs(h[p][c]) < 1e-300) return false;
    if (p != c) {
      for (int k = 0; k < n; ++k) std::swap(h[p][k], h[c][k]);
      std::swap(g[p], g[c]);
    }
    for (int r = c + 1; r < n; ++r) {
      const double f = h[r][c] / h[c][c];
      for (int k = c; k < n; ++k) h[r][k] -= f * h[c][k];
      g[r] -= f * g[c];
    }
  }
  for (int c = n - 1; c >= 0; --c) {
    for (int k = c + 1; k < n; ++k) g[c] -= h[c][k] * g[k];
    g[c] /= h[c][c];
  }
  return true;
}
}  // namespace

std::array<double, 4> QuadMixer::allocate_tolerant(const Eigen::Vector4d& d) const noexcept {
  // Priorities as weights on the wrench error: a roll or pitch torque error
  // weighs as three times the thrust it would take at the rotors' mean arm
  // (torque_weight_; the Iris: 0.08 N m as 1 N), yaw a ten-thousandth of
  // thrust, none when a rotor is lost. Much more weight on the torques and a
  // vehicle that lost a rotor drops its thrust to fight a tilt it cannot
  // hold before it spins (it falls); much less and it tips over. In N m the
  // weight was the Iris's on every airframe: the 4.5 kg quad, its arms 1.7
  // times as long, cut its collective to nothing and fell.
  const Eigen::Vector4d w(torque_weight_, torque_weight_, lost_ >= 0 ? 0.0 : 1e-4, 1.0);
  std::array<double, 4> best{};
  double best_cost = std::numeric_limits<double>::infinity();
  int active[4], n_active = 0;
  for (int i = 0; i < 4; ++i) {
    if (i != lost_) active[n_active++] = i;
  }
  int combos = 1;
  for (int k = 0; k < n_active; ++k) combos *= 3;
  for (int code = 0; code < combos; ++code) {
    // Each active rotor free (0), at zero (1) or at full (2).
    Eigen::Vector4d t = Eigen::Vector4d::Zero();
    int free_idx[4], n_free = 0;
    for (int k = 0, c = code; k < n_active; ++k, c /= 3) {
      const int i = active[k];
      if (c % 3 == 0) free_idx[n_free++] = i;
      if (c % 3 == 2) t[i] = max_thrust_;
    }
    if (n_free > 0) {
      // min || W^1/2 (B_F t_F - (d - B t_fixed)) ||^2, with a small ridge for
      // the directions no weighted output sees (yaw given up).
      const Eigen::Vector4d r = d - allocation_ * t;
      double h[4][4], g[4];
      for (int a2 = 0; a2 < n_free; ++a2) {
        const auto ca = allocation_.col(free_idx[a2]);
        g[a2] = ca.dot(w.cwiseProduct(r));
        for (int b2 = 0; b2 < n_free; ++b2) h[a2][b2] = ca.dot(w.cwiseProduct(allocation_.col(free_idx[b2])));
        h[a2][a2] += 1e-9;
      }
      if (!solve_small(h, g, n_free)) continue;
      bool inside = true;
      for (int a2 = 0; a2 < n_free; ++a2) {
        inside = inside && g[a2] >= -kSlack && g[a2] <= max_thrust_ + kSlack;
        t[free_idx[a2]] = std::clamp(g[a2], 0.0, max_thrust_);
      }
      if (!inside) continue;
    }
    const Eigen::Vector4d e = allocation_ * t - d;
    const double cost = e.dot(w.cwiseProduct(e)) + 1e-12 * t.squaredNorm();
    if (cost < best_cost) {
      best_cost = cost;
      for (int i = 0; i < 4; ++i) best[std::size_t(i)] = t[i];
    }
  }
  return best;
}

MixerOutput QuadMixer::mix(double thrust, const Eigen::Vector3d& torque) const noexcept {
  const double collective = std::isfinite(thrust) ? std::max(thrust, 0.0) : 0.0;
  const Eigen::Vector3d tau = torque.allFinite() ? torque : Eigen::Vector3d::Zero();

  if (tolerant_) {
    const Eigen::Vector4d demanded(tau.x(), tau.y(), tau.z(), collective);
    MixerOutput out;
    out.rotor_thrust = allocate_tolerant(demanded);
    for (std::size_t i = 0; i < 4; ++i) out.command[i] = std::sqrt(out.rotor_thrust[i] / max_thrust_);
    out.wrench_achieved = wrench(out.rotor_thrust);
    const Eigen::Vector4d unallocated = demanded - out.wrench_achieved;
    const double tol_torque = 1e-4 * (1.0 + tau.cwiseAbs().maxCoeff());
    const double tol_thrust = 1e-4 * (1.0 + collective);
    out.saturation.roll = flag(unallocated[kRoll], tol_torque);
    out.saturation.pitch = flag(unallocated[kPitch], tol_torque);
    out.saturation.yaw = lost_ >= 0 ? AxisSaturation{true, true} : flag(unallocated[kYaw], tol_torque);
    out.saturation.thrust = flag(unallocated[kThrust], tol_thrust);
    return out;
  }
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
