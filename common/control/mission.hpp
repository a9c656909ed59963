// Mission planner: turns a mission description into a deterministic setpoint
// trajectory for the cascaded controller (control/setpoint.hpp). World NED.
//
// Every mission starts with a vertical take-off from the start position to
// `altitude_m` above it (skipped when 0). Then:
//  - hover:     hold the take-off point forever;
//  - waypoints: fly straight segments to each waypoint in turn, each with a
//               trapezoidal velocity profile (accelerate at max_accel, cruise at
//               the waypoint's or the mission's speed, decelerate to a stop at the
//               corner), hold hold_s there, turn the heading linearly with the
//               progress along the segment; after the last waypoint hold it, or
//               with `loop` fly back to the first and repeat forever. A waypoint
//               not above the start (z >= start z: the ground it took off from)
//               is a landing: that segment runs at land_speed without the final
//               deceleration and then keeps a land_speed descent feed-forward,
//               so the vehicle touches down and the controller stops the motors;
//  - random:    waypoints drawn from `random.seed` (std::mt19937_64) inside a box
//               around the start, at random altitudes above it, speeds, headings
//               and hold times, then flown as `waypoints`.
// The setpoint carries position, velocity and acceleration feed-forward and is a
// pure function of time.
#pragma once

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "config/schema.hpp"
#include "control/setpoint.hpp"

namespace rotorguard::control {

enum class MissionType { kHover, kWaypoints, kRandom };

struct Waypoint {
  Eigen::Vector3d position{0, 0, 0};  // NED [m]
  double yaw = 0.0;                   // heading on arrival [rad]
  double hold_s = 0.0;                // time to hold on arrival [s]
  double speed = 0.0;                 // cruise speed towards it [m/s]; 0: the mission's
};

struct RandomMissionConfig {
  std::uint64_t seed = 1;
  int count = 5;              // waypoints to draw
  double box_m = 10.0;        // north/east offsets from the start in [-box_m, box_m] [m]
  double min_alt = 2.0;       // altitude above the start [m]
  double max_alt = 10.0;      // [m]
  double min_speed = 0.5;     // cruise speed per segment [m/s]
  double max_speed = 3.0;     // [m/s]
  double max_hold_s = 2.0;    // hold per waypoint, uniform in [0, max_hold_s] [s]
};

struct MissionConfig {
  MissionType type = MissionType::kHover;
  double altitude_m = 5.0;      // take-off altitude above the start [m]
  double takeoff_speed = 1.0;   // vertical cruise speed of the take-off [m/s]
  std::vector<Waypoint> waypoints;  // NED, absolute (type waypoints)
  double land_speed = 0.7;      // descent speed of a landing segment [m/s] (PX4 MPC_LAND_SPEED)
  double cruise_speed = 2.0;    // default segment speed [m/s]
  double max_accel = 1.0;       // trapezoid acceleration [m/s^2]
  bool loop = false;
  RandomMissionConfig random{};
};

// Schema of a mission node: {type, altitude_m, takeoff_speed, land_speed, waypoints:
// [{position, yaw, hold_s, speed}], cruise_speed, max_accel, loop,
// random: {seed, count, box_m, min_alt, max_alt, min_speed, max_speed, max_hold_s}}.
config::Schema mission_schema();

// Validates a mission node (e.g. a sub-document of a scenario file) with
// config::validate and converts it; throws config::ConfigError "file:line: key: what".
MissionConfig parse_mission(const YAML::Node& node, const std::string& file,
                            const std::string& key_prefix = {});

class MissionPlanner {
 public:
  // start: where the vehicle is [NED m]; start_yaw: its heading [rad].
  // Altitudes (the take-off altitude, a random mission's) count from the
  // ground below the start: start.z() for a vehicle standing there, or
  // ground_z for one taken over in the air (a restarted controller), which
  // then flies from where it is to the mission's altitude, not that much
  // higher. Throws std::invalid_argument on an inconsistent config (no
  // waypoints, speeds <= 0).
  MissionPlanner(const MissionConfig& config, const Eigen::Vector3d& start, double start_yaw = 0.0);
  MissionPlanner(const MissionConfig& config, const Eigen::Vector3d& start, double start_yaw, double ground_z);

  // The setpoint at mission time t [s] (t < 0 holds the start).
  [[nodiscard]] Setpoint setpoint(double t) const noexcept;
  // True once the last target is reached and its hold is over; never with loop.
  [[nodiscard]] bool done(double t) const noexcept;
  // Index into targets() of the target being flown to or held at time t.
  [[nodiscard]] std::size_t waypoint_index(double t) const noexcept;

  // Resolved targets: [0] the take-off point, then the mission's waypoints
  // (drawn ones for random missions).
  const std::vector<Waypoint>& targets() const noexcept { return targets_; }
  // Time of the first pass through all targets, holds included [s].
  double duration() const noexcept { return prefix_duration_; }

 private:
  struct Leg {
    Eigen::Vector3d from{0, 0, 0};
    Eigen::Vector3d direction{0, 0, 0};  // unit, or zero for a zero-length leg
    double length = 0.0;                 // [m]
    double yaw_from = 0.0, yaw_delta = 0.0;  // [rad], delta wrapped
    double accel = 0.0, peak_speed = 0.0;    // [m/s^2], [m/s]
    double t_accel = 0.0, t_cruise = 0.0, t_move = 0.0, t_hold = 0.0;  // [s]
    double t_start = 0.0;                // mission time the leg starts [s]
    bool landing = false;                // ends on the ground: no deceleration, then descend
    std::size_t target = 0;              // index into targets_
    double duration() const noexcept { return t_move + t_hold; }
  };

  Leg make_leg(std::size_t from, std::size_t to, double t_start) const;
  const Leg& leg_at(double t, double& tau) const noexcept;
  static Setpoint evaluate(const Leg& leg, double tau, const Waypoint& target) noexcept;

  MissionConfig config_;
  double ground_z_ = 0.0;  // the start's z: targets at or below it are landings [m]
  std::vector<Waypoint> targets_;
  std::vector<Leg> prefix_;  // take-off, then start -> ... -> last target
  std::vector<Leg> cycle_;   // with loop: last -> first -> ... -> last, repeated
  double prefix_duration_ = 0.0;
  double cycle_duration_ = 0.0;
};

// Waypoints of a random mission around start (what MissionPlanner flies).
std::vector<Waypoint> draw_random_waypoints(const RandomMissionConfig& config, const Eigen::Vector3d& start);

}  // namespace rotorguard::control
