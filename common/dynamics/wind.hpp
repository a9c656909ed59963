// Wind: a steady wind of a speed and direction, discrete gusts and Dryden
// turbulence in the MIL-F-8785C low-altitude form (below 1000 ft):
//   L_w = h,  L_u = L_v = h / (0.177 + 0.000823 h)^1.2          [ft]
//   sigma_w = 0.1 W20,  sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4
// with W20 the wind speed at 20 ft. The frozen-turbulence hypothesis turns these
// spatial spectra into temporal ones with time constants T = L / V, V the
// airspeed. At hover V -> 0 and T -> infinity, where the hypothesis breaks: we use
// V = max(airspeed, mean wind speed, 1 m/s), so a hovering vehicle in still air
// still sees turbulence that evolves on the scale of L / (1 m/s).
// Components: u along the mean wind, v across it, w vertical (down, NED).
//
// Discrete gusts follow MIL-F-8785C's "1-cosine" shape, in time rather than
// distance: a gust of onset t0, duration T, amplitude A and vertical amplitude
// A_down adds, for t0 <= t <= t0 + T,
//   s(t) = (1 - cos(2 pi (t - t0) / T)) / 2          (0 at both ends, 1 at t0 + T/2)
//   A s(t) horizontally, blowing FROM `direction` (like the mean wind), and
//   A_down s(t) on z (NED, positive down);
// nothing outside. Gusts add to each other, to the mean wind and to the turbulence.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <random>
#include <vector>

#include "config/schema.hpp"

namespace rotorguard::dynamics {

struct WindParams {
  struct Gust {
    double onset = 0;      // t0: simulation time it starts [s]
    double duration = 1;   // T [s]; a gust with T <= 0 adds nothing
    double amplitude = 0;  // A: horizontal peak, reached at t0 + T/2 [m/s]
    double direction = 0;  // where it blows FROM, clockwise from north [rad]
    double down = 0;       // A_down: vertical peak, positive down (NED) [m/s]
  };
  double speed = 0.0;          // mean wind at the vehicle [m/s]
  double direction = 0.0;      // where it blows FROM, clockwise from north [rad]
  double turbulence_w20 = 0.0; // wind speed at 20 ft for the Dryden intensities [m/s]; 0 = no turbulence
  std::vector<Gust> gusts;     // discrete gusts, any order, may overlap
};

// The sum of the gusts at simulation time t [s], world NED [m/s].
Eigen::Vector3d gust_velocity(const std::vector<WindParams::Gust>& gusts, double t) noexcept;

// Schema of `wind` in YAML (plant files, scenario wind changes):
//   {speed: 3.0, direction: 1.57, turbulence_w20: 5.0,
//    gusts: [{onset: 12.0, duration: 2.0, amplitude: 6.0, direction: 0.5, down: -1.0}]}
// speed, direction and turbulence_w20 default to 0, gusts to none. In a gust,
// onset, duration and amplitude are required and down defaults to 0; a gust
// without a direction blows from the wind's direction (that is, from 0 when the
// wind gives none either). The schema cannot express that default, so the key
// stays absent after validation and wind_from() applies it.
config::Schema wind_schema();
// A validated node (of wind_schema()) as WindParams.
WindParams wind_from(const YAML::Node& validated);

class DrydenTurbulence {
 public:
  DrydenTurbulence(const WindParams& params, std::uint64_t seed);

  // Advances the clock and the turbulence by dt at altitude h [m] and airspeed
  // V [m/s]; returns the wind velocity (mean + gusts + turbulence) in world NED
  // [m/s], the gusts taken at the end of the step (time() after it).
  Eigen::Vector3d step(double dt, double altitude, double airspeed) noexcept;

  // Switches to new parameters mid-flight (a wind change): the clock and the
  // turbulence filters carry on, so the turbulence stays continuous. The first-
  // order u state is in m/s and relaxes to a new intensity over one time
  // constant; v and w scale with the new intensity at once. A change of
  // direction turns the u/v axes with the mean wind. Gust onsets stay in
  // simulation time (not relative to the switch).
  void set_params(const WindParams& params);

  // Simulation time: 0 at construction plus every step's dt [s].
  double time() const noexcept { return t_; }

  // MIL-F-8785C low-altitude scales and intensities at altitude h [m] (SI).
  static void scales(double altitude, double w20, double& L_u, double& L_w, double& sigma_u, double& sigma_w) noexcept;
  const WindParams& params() const noexcept { return p_; }

 private:
  WindParams p_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  double t_ = 0;            // simulation clock [s]
  double u_ = 0;            // first-order state
  double v1_ = 0, v2_ = 0;  // second-order states
  double w1_ = 0, w2_ = 0;
};

}  // namespace rotorguard::dynamics
