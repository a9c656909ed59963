// Gains of rotorguard's cascaded multicopter controller.
//
// The attitude part is the paper's cascade (the paper "Fault Detection in Rotors of Quadcopter UAV Using Convolutional Neural Network",
// section 3.2): outer P loops on roll/pitch angle, inner PI loops on roll/pitch
// rate, and a PID loop on yaw angle. Table 1 is the nominal set
// (config/gains/paper_table1.yaml), Table 2 the "after fault injection" set
// (config/gains/paper_table2.yaml). The paper gives no position/altitude loops;
// those use PX4 multicopter defaults in acceleration units (MPC_*_P, MPC_*_VEL_*_ACC).
//
// Unit mapping (normalised torque)
// --------------------------------
// The paper's rate gains (Kp = Ki = 0.04) act on a dimensionless torque, as PX4's
// rate controller does. rotorguard defines one unit of normalised torque about
// body axis j as the torque that gives the angular acceleration alpha_ref[j]:
//
//     torque_j [N m] = torque_n_j * I_jj [kg m^2] * alpha_ref_j [rad/s^2]
//
// so a gain set means the same closed loop on any vehicle. alpha_ref is the YAML
// key `torque_unit_angular_accel`. The defaults, for the paper's Table 1:
//  - roll, pitch: 1000 rad/s^2. The rate loop is then p' = 1000 * 0.04 * e_p, a
//    crossover of Kp*alpha_ref = 40 rad/s (36 rad/s once the 12.5 ms motor lag
//    is counted): 4.7x the outer attitude loop (8.5 rad/s). Phase margin with the
//    Iris motor lag and the 2 ms half-sample hold of a 250 Hz loop: 60 deg (46 deg
//    with the 25 ms spin-down lag).
//  - yaw: 2.5 rad/s^2. The yaw PID closes s^3 + Kd*a s^2 + Kp*a s + Ki*a. With
//    Kp = Ki = Kd (Table 1) its dominant pair tends to s^2 + s + 1 (zeta 0.5,
//    wn 1 rad/s) for any a >= 2, so no choice of a removes the overshoot of the
//    paper's yaw loop (~35% to a yaw step, derivative on the measured rate).
//    a = 2.5 puts the third, real pole at 9.7 rad/s (well inside the 80 rad/s
//    motor bandwidth, zeta of the pair 0.47) and keeps the yaw torque for a 1 rad
//    error (4.28 * 0.055225 * 2.5 = 0.59 N m) inside the Iris's ~0.8 N m of yaw
//    authority at hover. See tests/closed_loop_test.cpp.
#pragma once

#include <Eigen/Core>

#include <string>

#include "config/schema.hpp"
#include "config/print_schema.hpp"

namespace rotorguard::control {

// The default gain set, relative to the repository/install root
// (for util::resolve_shipped): the paper's Table 1.
inline constexpr const char* kDefaultGainsFile = "config/gains/paper_table1.yaml";

// PI(D) gains of one axis. The integral term is stored in output units, so a
// gain switch at run time does not make the output jump.
struct PidGains {
  double p = 0.0;                 // output per unit error
  double i = 0.0;                 // output per unit error-second
  double d = 0.0;                 // output per unit error-rate
  double integrator_limit = 0.0;  // |integral term| bound, in output units
};

struct ControllerGains {
  std::string name = "paper_table1";

  // Outer P loops: roll/pitch rate setpoint per rad of tilt error [1/s]
  // (paper Table 1 rows 3 and 1).
  double roll_p = 8.57;
  double pitch_p = 8.5;
  double max_roll_pitch_rate = 3.84;  // rate setpoint limit [rad/s] (PX4 MC_ROLLRATE_MAX 220 deg/s)

  // Inner PI rate loops: normalised torque per rad/s, per rad (Table 1 rows 4, 2);
  // integrator limit in normalised torque (0.05 = 1.46 N m on the Iris, half its
  // roll authority; a 40% thrust loss on one rotor needs ~0.011).
  PidGains roll_rate{0.04, 0.04, 0.0, 0.05};
  PidGains pitch_rate{0.04, 0.04, 0.0, 0.05};

  // Yaw PID from yaw angle error to normalised yaw torque (Table 1 row 5):
  // torque_n = p*e + i*int(e) - d*yaw_rate. Limit 1.5 = 0.21 N m on the Iris.
  PidGains yaw{4.28, 4.28, 4.28, 1.5};

  // alpha_ref per body axis [rad/s^2] (see the unit mapping above).
  Eigen::Vector3d torque_unit_angular_accel{1000.0, 1000.0, 2.5};

  // Position P loops: velocity setpoint per m of error [1/s] (MPC_XY_P, MPC_Z_P).
  double horizontal_position_p = 0.95;
  double vertical_position_p = 1.0;
  // Velocity PID loops to acceleration [m/s^2 per m/s, per m, per m/s^2]
  // (MPC_XY_VEL_*_ACC, MPC_Z_VEL_*_ACC); integrator limits in m/s^2.
  PidGains horizontal_velocity{1.8, 0.4, 0.2, 3.0};
  PidGains vertical_velocity{4.0, 2.0, 0.0, 4.0};

  double max_horizontal_speed = 12.0;  // [m/s] MPC_XY_VEL_MAX
  double max_speed_up = 3.0;           // [m/s] MPC_Z_VEL_MAX_UP
  double max_speed_down = 1.5;         // [m/s] MPC_Z_VEL_MAX_DN
  double max_tilt = 0.6108652;         // [rad] 35 deg
  // Collective thrust limits as fractions of the vehicle's total maximum thrust
  // (MPC_THR_MIN 0.12; max below 1 keeps headroom for attitude control).
  double thrust_min = 0.12;
  double thrust_max = 0.9;
};

// Schema of a gains YAML file: every key optional with the Table 1 value above
// as its default, each with unit, range and doc.
config::Schema gains_schema();
config::FileSchema gains_file_schema();

// Loads and validates a gains YAML file; throws config::ConfigError
// ("file:line: key: what") on any problem.
ControllerGains load_gains(const std::string& path);
// The same from YAML text (e.g. a gain switch received over DDS); `origin`
// names it in errors.
ControllerGains parse_gains(const std::string& yaml_text, const std::string& origin);
// A node already validated against gains_schema() (from `file`) as gains.
ControllerGains gains_from(const YAML::Node& validated_root, const std::string& file);

}  // namespace rotorguard::control
