// rotorguard-fit: a vehicle file identified from one nominal flight's IMU and
// motor commands (a recording; a PX4 or ArduPilot log once rotorguard-import
// made it one), around a base vehicle file that gives what a flight cannot
// tell: the geometry, the mass (unless the recording says it), the top rotor
// speed, the moment constant and the IMU's bias random walks.
//
// Identified, in the flight's air time (from take-off + settle to landing):
//  - thrust constant and motor lags (up and down): the rotor speeds follow
//    the commands through the first-order lag of the vehicle model (target
//    u * max_rotor_speed), and the measured specific force z is
//    -k sum(w_i^2) / m; for each pair of lags on a log grid (refined once)
//    k is the least-squares fit, and the pair of least residual wins;
//  - inertia about each axis, where the flight turns enough: the body rates'
//    derivative against the rotor torques the fitted motors give (both
//    smoothed alike, 11 samples), I = sum(tau^2) / sum(tau * dw/dt) with an
//    intercept (a trim torque); an axis whose fit explains less than half the
//    variance keeps the base's value, and the report says so;
//  - gyro and accelerometer noise densities: the median of each channel's
//    power spectral density above 20 Hz (the lines apart, by the median),
//    N = sqrt(PSD / 2) for a one-sided PSD, as logged (after any filter of
//    the autopilot's);
//  - the propellers' residual imbalance: the once-per-revolution line of the
//    in-plane specific force near the hover rotor frequency; its power above
//    the noise floor, sum over rotors of (R_i / m)^2, gives their RMS R, which
//    every rotor gets (the four lines are not told apart). Two rotors of one
//    sense at one speed add coherently, by their relative phase: the line's
//    power lies between their difference's and their sum's, so the RMS is an
//    estimate of the order of the imbalance, not of each rotor's.
#pragma once

#include <string>
#include <vector>

#include "dynamics/vehicle.hpp"
#include "recording/recording.hpp"

namespace rotorguard::fit {

struct FitOptions {
  double mass_kg = 0;         // 0: the recording's (flights.mass), else the base file's
  double settle_s = 2.0;      // after the take-off, before the fit window opens
};

struct Estimate {
  std::string name, unit;
  double value = 0, base = 0;  // fitted, and the base file's
  bool identified = false;
  std::string how;  // residual or why not
};

struct FitResult {
  dynamics::VehicleParams params;  // the base with every identified value
  std::vector<Estimate> estimates;
  double window_s = 0;             // air time fitted [s]
  std::size_t samples = 0;
  double hover_line_hz = 0, expected_line_hz = 0;  // the imbalance line found, and k's hover rotor frequency
  std::string report() const;      // text: one line per estimate, then what could not be identified
  const Estimate* find(const std::string& name) const;
};

// Throws std::runtime_error when the flight has no air time, too few samples
// or no motor commands.
FitResult fit_vehicle(const recording::FlightData& flight, const dynamics::VehicleParams& base, const FitOptions& o);

}  // namespace rotorguard::fit
