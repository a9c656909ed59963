// Setpoints that the mission planner produces and the cascaded controller tracks.
// World NED, SI units (docs/architecture.md). Plain structs, no DDS.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rotorguard::control {

// A trajectory point: the position loop tracks position and adds velocity and
// acceleration as feed-forward (zero for a plain position hold).
struct Setpoint {
  Eigen::Vector3d position{0, 0, 0};      // NED [m]
  Eigen::Vector3d velocity{0, 0, 0};      // NED [m/s], feed-forward
  Eigen::Vector3d acceleration{0, 0, 0};  // NED [m/s^2], feed-forward
  double yaw = 0.0;                       // heading, from north towards east [rad]
};

// Inner-loop setpoint, for attitude-only flight (tests, manual modes): the tilt
// and yaw of `attitude` are tracked and `collective_thrust` is passed to the mixer.
struct AttitudeSetpoint {
  Eigen::Quaterniond attitude{1, 0, 0, 0};  // body FRD -> world NED
  double collective_thrust = 0.0;           // along -z body [N]
};

}  // namespace rotorguard::control
