#include "dynamics/wind.hpp"

#include <algorithm>
#include <cmath>

namespace rotorguard::dynamics {

namespace {
constexpr double kFt = 0.3048;
constexpr double kPi = 3.14159265358979323846;
}  // namespace

DrydenTurbulence::DrydenTurbulence(const WindParams& params, std::uint64_t seed) : p_(params), rng_(seed) {}

void DrydenTurbulence::scales(double altitude, double w20, double& L_u, double& L_w, double& sigma_u,
                              double& sigma_w) noexcept {
  const double h = std::clamp(altitude / kFt, 10.0, 1000.0);  // the form holds from 10 to 1000 ft
  const double k = 0.177 + 0.000823 * h;
  L_w = h * kFt;
  L_u = h / std::pow(k, 1.2) * kFt;
  sigma_w = 0.1 * w20;
  sigma_u = sigma_w / std::pow(k, 0.4);
}

Eigen::Vector3d DrydenTurbulence::step(double dt, double altitude, double airspeed) noexcept {
  // Mean wind blows from `direction`: its velocity points the other way.
  const Eigen::Vector3d mean(-p_.speed * std::cos(p_.direction), -p_.speed * std::sin(p_.direction), 0.0);
  if (p_.turbulence_w20 <= 0) return mean;
  double L_u, L_w, s_u, s_w;
  scales(altitude, p_.turbulence_w20, L_u, L_w, s_u, s_w);
  const double V = std::max({airspeed, p_.speed, 1.0});
  // u: first order, Phi(w) = s^2 (2T/pi) / (1 + T^2 w^2): exact discretisation
  // of the Gauss-Markov process with variance s^2 and time constant T.
  const double Tu = L_u / V;
  const double a = std::exp(-dt / Tu);
  u_ = a * u_ + s_u * std::sqrt(1.0 - a * a) * normal_(rng_);
  // v, w: Phi(w) = s^2 (T/pi) (1 + 3 T^2 w^2) / (1 + T^2 w^2)^2, realised as
  // H(s) = s sqrt(T/pi) (1 + sqrt3 T s) / (1 + T s)^2 on white noise of
  // one-sided density 1 (variance pi/dt per sample): two first-order stages
  // z1, z2 and y = K (sqrt3 z1 + (1 - sqrt3) z2).
  auto second_order = [&](double L, double sigma, double& z1, double& z2) {
    const double T = L / V;
    const double K = sigma * std::sqrt(T / kPi);
    const double n = std::sqrt(kPi / dt) * normal_(rng_);
    const double b = std::exp(-dt / T);
    // Exact response of each stage to the held input over dt.
    const double z1_new = b * z1 + (1.0 - b) * n;
    z2 = b * z2 + (1.0 - b) * 0.5 * (z1 + z1_new);
    z1 = z1_new;
    return K * (std::sqrt(3.0) * z1 + (1.0 - std::sqrt(3.0)) * z2);
  };
  const double v = second_order(L_u, s_u, v1_, v2_);
  const double w = second_order(L_w, s_w, w1_, w2_);
  // u along the mean wind's direction of travel, v to its right, w down.
  const double heading = p_.direction + kPi;
  const Eigen::Vector3d gust(u_ * std::cos(heading) - v * std::sin(heading),
                             u_ * std::sin(heading) + v * std::cos(heading), w);
  return mean + gust;
}

}  // namespace rotorguard::dynamics
