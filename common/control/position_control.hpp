// Position and altitude loops (PX4 PositionControl structure; the paper gives no
// outer loops). World NED, z down; thrust along -z body.
//
//   position P (+ velocity feed-forward, limited) -> velocity setpoint
//   velocity PID (D on the measured acceleration) + acceleration feed-forward
//     -> acceleration setpoint a
//   thrust direction body_z = normalise(-a_x, -a_y, g): tilt from the horizontal
//   demand only, limited to max_tilt; collective thrust m (g - a_z) / cos(tilt)
//   [N], so the vertical demand is met at any tilt, clamped to the thrust limits;
//   attitude setpoint from body_z and the yaw setpoint.
//
// Anti-windup: vertically, no integration towards a clamped or mixer-saturated
// collective; horizontally PX4's tracking anti-windup on the tilt-limited
// acceleration; integrals clamped (m/s^2) and frozen on demand (on the ground).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "control/gains.hpp"
#include "control/mixer.hpp"
#include "control/setpoint.hpp"

namespace rotorguard::control {

// Attitude whose body z axis is body_z (unit, NED) with heading yaw [rad]
// (PX4 ControlMath::bodyzToAttitude).
[[nodiscard]] Eigen::Quaterniond attitude_from_thrust(const Eigen::Vector3d& body_z, double yaw) noexcept;

// Low-passed finite difference of the measured velocity, for the velocity D term.
class VelocityDerivative {
 public:
  explicit VelocityDerivative(double time_constant = 0.02) noexcept : tau_(time_constant) {}
  // Returns d(velocity)/dt [m/s^2]; zero on the first call after reset().
  const Eigen::Vector3d& update(const Eigen::Vector3d& velocity, double dt) noexcept;
  void reset() noexcept { primed_ = false; value_.setZero(); }
  const Eigen::Vector3d& value() const noexcept { return value_; }

 private:
  double tau_;  // [s] 20 ms: 8 Hz, above the position loops, below the 125 Hz Nyquist
  bool primed_ = false;
  Eigen::Vector3d last_{0, 0, 0};
  Eigen::Vector3d value_{0, 0, 0};
};

struct PositionControlOutput {
  Eigen::Vector3d velocity_setpoint{0, 0, 0};      // NED, after limits [m/s]
  Eigen::Vector3d acceleration_setpoint{0, 0, 0};  // NED, feed-forward + PID [m/s^2]
  Eigen::Vector3d thrust{0, 0, 0};                 // force along -body_z, NED [N]
  double collective_thrust = 0.0;                  // [N]
  Eigen::Quaterniond attitude_setpoint{1, 0, 0, 0};
};

class PositionControl {
 public:
  // mass [kg]; max_total_thrust: all rotors at full speed [N].
  PositionControl(double mass, double max_total_thrust) noexcept;
  void set_gains(const ControllerGains& gains) noexcept;

  // position, velocity: NED; velocity_dot: measured acceleration [m/s^2];
  // thrust_saturation: the mixer's collective flags from the previous step.
  [[nodiscard]] PositionControlOutput update(const Eigen::Vector3d& position, const Eigen::Vector3d& velocity,
                                             const Eigen::Vector3d& velocity_dot, const Setpoint& setpoint,
                                             double dt, const AxisSaturation& thrust_saturation,
                                             bool freeze_integrator) noexcept;

  void reset() noexcept { integral_.setZero(); }
  const Eigen::Vector3d& integral() const noexcept { return integral_; }  // [m/s^2]

 private:
  Eigen::Vector3d velocity_setpoint(const Eigen::Vector3d& position, const Setpoint& sp) const noexcept;
  void integrate(Eigen::Vector3d error, const Eigen::Vector3d& acc_sp, const PositionControlOutput& out,
                 double dt, const AxisSaturation& thrust_saturation) noexcept;
  void clamp_integral() noexcept;

  double mass_;
  double max_total_thrust_;
  // The numbers of ControllerGains this loop uses (no strings: set_gains stays noexcept).
  struct Gains {
    double horizontal_position_p = 0, vertical_position_p = 0;
    PidGains horizontal_velocity{}, vertical_velocity{};
    double max_horizontal_speed = 0, max_speed_up = 0, max_speed_down = 0;
    double max_tilt = 0, thrust_min = 0, thrust_max = 0;
  };
  Gains g_{};
  Eigen::Vector3d integral_{0, 0, 0};
};

}  // namespace rotorguard::control
