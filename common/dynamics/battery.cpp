#include "dynamics/battery.hpp"

#include <algorithm>
#include <cmath>

namespace rotorguard::dynamics {

namespace {
constexpr double kAirDensity = 1.225;  // [kg/m^3], sea level ISA
constexpr double kPi = 3.14159265358979323846;
}  // namespace

double Battery::open_circuit_voltage() const noexcept {
  return p_.cells * (p_.cell_empty + (p_.cell_full - p_.cell_empty) * soc_);
}

void Battery::step(const Eigen::Vector4d& thrust, double dt) noexcept {
  const double disc = kPi * p_.rotor_radius * p_.rotor_radius;
  double power = 0;
  for (int i = 0; i < 4; ++i) {
    const double t = std::max(0.0, thrust[i]);
    power += std::pow(t, 1.5) / std::sqrt(2.0 * kAirDensity * disc) / p_.figure_of_merit;
  }
  power /= p_.drive_efficiency;
  // Solve P = V I with V = Voc - R I for the smaller current (the stable branch).
  const double voc = open_circuit_voltage(), r = p_.internal_resistance;
  const double disc_i = voc * voc - 4.0 * r * power;
  const double i_motor = disc_i > 0 ? (voc - std::sqrt(disc_i)) / (2.0 * r) : voc / (2.0 * r);
  current_ = i_motor + p_.idle_current;
  voltage_ = voc - r * current_;
  soc_ = std::max(0.0, soc_ - current_ * dt / (p_.capacity_ah * 3600.0));
}

}  // namespace rotorguard::dynamics
