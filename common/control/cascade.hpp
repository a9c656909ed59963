// rotorguard's flight controller: the paper's attitude cascade (seed section 3.2,
// Tables 1/2) under PX4-style position/altitude loops, over a quad-X mixer.
//
//   Setpoint --PositionControl--> attitude setpoint + collective [N]
//            --AttitudeControl--> roll/pitch rate setpoint, normalised yaw torque
//            --RateControl------> normalised roll/pitch torque
//            -- x I x alpha_ref -> torque [N m] --QuadMixer--> MotorCommands
//
// The mixer's saturation flags of one step gate the integrators of the next.
// Integrators are frozen while the vehicle is on the ground (phase kLanded) and the
// motors are stopped while it is on the ground and not asked to climb, or crashed.
// set_gains() switches gain sets in flight without a jump: every integral is
// kept in output units and rescaled if the torque unit mapping changes.
// set_reaction() puts the controller in a fault-tolerant mode
// (control/reaction.hpp): the mixer's effectiveness, yaw given up for a lost
// rotor with the spin's gyroscopic torque w x Iw fed forward to the roll and
// pitch loops, or a gentler gain set; kNone returns to normal.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>

#include "control/attitude_control.hpp"
#include "control/gains.hpp"
#include "control/mixer.hpp"
#include "control/position_control.hpp"
#include "control/rate_control.hpp"
#include "control/reaction.hpp"
#include "control/setpoint.hpp"
#include "dynamics/state.hpp"
#include "dynamics/vehicle.hpp"

namespace rotorguard::control {

// Intermediate values of the last update(), for logging and tests.
struct CascadeStatus {
  double dt = 0.0;          // control period used, after the guard [s]
  bool dt_clamped = false;  // the given dt was outside [kMinDt, kMaxDt] (or not finite)
  bool idle = false;        // motors stopped (on the ground and not climbing, crashed, bad state)
  bool position_mode = false;  // false after update_attitude()
  Eigen::Vector3d velocity_setpoint{0, 0, 0};      // NED [m/s]
  Eigen::Vector3d acceleration_setpoint{0, 0, 0};  // NED [m/s^2]
  Eigen::Quaterniond attitude_setpoint{1, 0, 0, 0};
  double collective_thrust = 0.0;         // demanded [N]
  Eigen::Vector3d tilt_error{0, 0, 0};    // body FRD [rad]
  double yaw_error = 0.0;                 // wrapped [rad]
  Eigen::Vector3d rate_setpoint{0, 0, 0};  // body [rad/s]; z stays 0: yaw has no rate loop
  Eigen::Vector3d torque_normalised{0, 0, 0};  // gains.hpp unit mapping
  Eigen::Vector3d torque{0, 0, 0};             // demanded, body FRD [N m]
  Eigen::Vector2d rate_integral{0, 0};         // roll, pitch [normalised torque]
  double yaw_integral = 0.0;                   // [normalised torque]
  Eigen::Vector3d velocity_integral{0, 0, 0};  // NED [m/s^2]
  MixerOutput mixer{};  // rotor thrusts, commands, achieved wrench, saturation flags
};

class CascadedController {
 public:
  // Guard on the control period, as PX4 does: a late or early tick must not turn
  // into a huge or a zero integration step. 250 Hz is the default rate.
  static constexpr double kMinDt = 0.0002;    // [s]
  static constexpr double kMaxDt = 0.02;      // [s]
  static constexpr double kDefaultDt = 0.004; // [s]
  // On the ground, a position setpoint less than this above the vehicle keeps the
  // motors stopped [m].
  static constexpr double kTakeoffMargin = 0.1;

  // Throws std::invalid_argument on a vehicle the mixer cannot invert.
  CascadedController(const dynamics::VehicleParams& vehicle, const ControllerGains& gains);

  // Switches the gain set at run time, keeping every integral's output continuous
  // (in N m and m/s^2), clamped to the new set's limits. Copies the set's name.
  // During a reaction the switch waits for its release.
  void set_gains(const ControllerGains& gains);
  // The gains in force: those set (set_gains) while no reaction stands; under
  // a reaction the gains this controller was made with (its own tuning, not
  // a switch that came later: a switched-in set that oscillates on a healthy
  // vehicle crashes a weak one), their gentler version under kGentle.
  const ControllerGains& gains() const noexcept { return gains_; }

  // The fault-tolerant mode; a change takes effect at the next update().
  void set_reaction(const Reaction& reaction);
  const Reaction& reaction() const noexcept { return reaction_; }
  // The gains kGentle flies with: attitude and rate loops at 60% and 70% of
  // `gains`, tilt at most 0.3 rad, 2 m/s horizontally.
  static ControllerGains gentle(const ControllerGains& gains);

  // Full cascade from a trajectory setpoint. dt: time since the last update [s].
  [[nodiscard]] dynamics::MotorCommands update(const dynamics::RigidBodyState& state,
                                               const Setpoint& setpoint, double dt) noexcept;
  // Attitude and rate loops only, from an attitude setpoint with collective thrust.
  [[nodiscard]] dynamics::MotorCommands update_attitude(const dynamics::RigidBodyState& state,
                                                        const AttitudeSetpoint& setpoint, double dt) noexcept;

  // Clears all integrators, the velocity derivative and the saturation memory.
  void reset() noexcept;

  const CascadeStatus& status() const noexcept { return status_; }
  const QuadMixer& mixer() const noexcept { return mixer_; }

 private:
  double guard_dt(double dt) noexcept;
  void apply_gains(const ControllerGains& gains);
  Eigen::Vector2d relaxed_hover_rates(const Eigen::Vector3d& w, double collective) const noexcept;
  dynamics::MotorCommands idle() noexcept;
  dynamics::MotorCommands inner(const dynamics::RigidBodyState& state, const Eigen::Quaterniond& attitude_sp,
                                double collective, double dt, bool on_ground) noexcept;

  QuadMixer mixer_;
  Eigen::Vector3d inertia_;   // diagonal [kg m^2]
  std::array<Eigen::Vector3d, 4> rotor_positions_;  // body FRD [m]
  double motor_lag_ = 0.0;    // motor_tau_up + motor_tau_down [s]
  // The share of motor_lag_ that is the motors' time constant when a
  // reaction leads its torques through the spin (inner()).
  static constexpr double kLagShare = 0.75;
  double max_total_thrust_;   // [N]
  ControllerGains gains_;
  ControllerGains base_gains_;  // as set_gains() gave them
  ControllerGains own_gains_;   // as constructed: the reactions fly these
  ControllerGains gains_for(ReactionMode mode) const;
  Reaction reaction_{};
  PositionControl position_;
  AttitudeControl attitude_;
  RateControl rate_;
  VelocityDerivative velocity_dot_;
  MixerSaturation saturation_{};  // flags of the previous step
  CascadeStatus status_{};
};

}  // namespace rotorguard::control
