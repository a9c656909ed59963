// Wind: a steady wind of a speed and direction plus Dryden turbulence in the
// MIL-F-8785C low-altitude form (below 1000 ft):
//   L_w = h,  L_u = L_v = h / (0.177 + 0.000823 h)^1.2          [ft]
//   sigma_w = 0.1 W20,  sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4
// with W20 the wind speed at 20 ft. The frozen-turbulence hypothesis turns these
// spatial spectra into temporal ones with time constants T = L / V, V the
// airspeed. At hover V -> 0 and T -> infinity, where the hypothesis breaks: we use
// V = max(airspeed, mean wind speed, 1 m/s), so a hovering vehicle in still air
// still sees turbulence that evolves on the scale of L / (1 m/s).
// Components: u along the mean wind, v across it, w vertical (down, NED).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <random>

namespace rotorguard::dynamics {

struct WindParams {
  double speed = 0.0;          // mean wind at the vehicle [m/s]
  double direction = 0.0;      // where it blows FROM, clockwise from north [rad]
  double turbulence_w20 = 0.0; // wind speed at 20 ft for the Dryden intensities [m/s]; 0 = no turbulence
};

class DrydenTurbulence {
 public:
  DrydenTurbulence(const WindParams& params, std::uint64_t seed);

  // Advances by dt at altitude h [m] and airspeed V [m/s]; returns the wind
  // velocity (mean + gust) in world NED [m/s].
  Eigen::Vector3d step(double dt, double altitude, double airspeed) noexcept;

  // MIL-F-8785C low-altitude scales and intensities at altitude h [m] (SI).
  static void scales(double altitude, double w20, double& L_u, double& L_w, double& sigma_u, double& sigma_w) noexcept;
  const WindParams& params() const noexcept { return p_; }

 private:
  WindParams p_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  double u_ = 0;            // first-order state
  double v1_ = 0, v2_ = 0;  // second-order states
  double w1_ = 0, w2_ = 0;
};

}  // namespace rotorguard::dynamics
