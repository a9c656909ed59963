// Mission planner: take-off, trapezoidal straight segments, random missions
// (see mission.hpp).
#include "control/mission.hpp"

#include "config/fields.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "control/attitude_control.hpp"

namespace rotorguard::control {
namespace {

using config::Schema;
constexpr double kPi = 3.14159265358979323846;

// Uniform in [lo, hi] from the top 53 bits of one mt19937_64 draw. The engine's
// output is fixed by the standard, std::uniform_real_distribution's algorithm is
// not: this keeps a seed's mission identical across standard libraries.
double uniform(std::mt19937_64& rng, double lo, double hi) {
  const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;  // [0, 1)
  return lo + (hi - lo) * u;
}


int line_of(const YAML::Node& node) {
  return node && node.Mark().line >= 0 ? node.Mark().line + 1 : 0;
}

std::string join(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

}  // namespace

std::vector<Waypoint> draw_random_waypoints(const RandomMissionConfig& c, const Eigen::Vector3d& start) {
  std::mt19937_64 rng(c.seed);
  std::vector<Waypoint> out;
  out.reserve(static_cast<std::size_t>(std::max(c.count, 0)));
  for (int i = 0; i < c.count; ++i) {
    Waypoint w;  // fixed draw order: north, east, altitude, yaw, speed, hold
    const double north = uniform(rng, -c.box_m, c.box_m);
    const double east = uniform(rng, -c.box_m, c.box_m);
    const double altitude = uniform(rng, c.min_alt, c.max_alt);
    w.position = start + Eigen::Vector3d(north, east, -altitude);
    w.yaw = uniform(rng, -kPi, kPi);
    w.speed = uniform(rng, c.min_speed, c.max_speed);
    w.hold_s = uniform(rng, 0.0, c.max_hold_s);
    out.push_back(w);
  }
  return out;
}

namespace {

using M = MissionConfig;

// A mission's keys, bound to MissionConfig's fields (their defaults); the
// waypoints are read by parse_mission().
const config::Fields<M>& mission_fields() {
  static const config::Fields<M> fields = [] {
    Schema waypoint = Schema::Map("one target, NED");
    waypoint.required("position", Schema::Vector(3, "m", -1e5, 1e5, "target position, NED"));
    waypoint.optional("yaw", Schema::Number("rad", -2 * kPi, 2 * kPi, "heading on arrival"), YAML::Node(0.0));
    waypoint.optional("hold_s", Schema::Number("s", 0.0, 86400.0, "hold time on arrival"), YAML::Node(0.0));
    waypoint.optional("speed", Schema::Number("m/s", 0.0, 30.0, "segment cruise speed; 0: cruise_speed"),
                      YAML::Node(0.0));
    config::Fields<M> f("mission (control/mission.hpp)");
    f.choice<MissionType>("type",
                          {{"hover", MissionType::kHover}, {"waypoints", MissionType::kWaypoints},
                           {"random", MissionType::kRandom}},
                          "mission kind", &M::type);
    f.bind("altitude_m", Schema::Number("m", 0.0, 1e4, "take-off altitude above the start"), &M::altitude_m);
    f.bind("takeoff_speed", Schema::Number("m/s", 0.05, 10.0, "vertical speed of the take-off"), &M::takeoff_speed);
    f.bind("land_speed", Schema::Number("m/s", 0.05, 3.0, "descent speed to a waypoint on the ground"), &M::land_speed);
    f.declare("waypoints", Schema::List(waypoint, 0, 100000, "targets of a waypoints mission"));
    f.bind("cruise_speed", Schema::Number("m/s", 0.05, 30.0, "default segment speed"), &M::cruise_speed);
    f.bind("max_accel", Schema::Number("m/s^2", 0.05, 20.0, "trapezoid acceleration"), &M::max_accel);
    f.bind("loop", Schema::Bool("repeat the waypoints forever"), &M::loop);
    f.section("random", "random mission (type random)");
    const auto random = [&f](const std::string& key, Schema schema, auto member) {
      using V = std::remove_reference_t<decltype(std::declval<RandomMissionConfig&>().*member)>;
      f.template bind<V>("random." + key, std::move(schema), [member](M& m) -> V& { return m.random.*member; });
    };
    random("seed", Schema::Integer(0, std::numeric_limits<long long>::max(), "std::mt19937_64 seed"),
           &RandomMissionConfig::seed);
    random("count", Schema::Integer(1, 10000, "waypoints to draw"), &RandomMissionConfig::count);
    random("box_m", Schema::Number("m", 0.0, 1e4, "north/east half-width around the start"), &RandomMissionConfig::box_m);
    random("min_alt", Schema::Number("m", 0.0, 1e4, "lowest altitude above the start"), &RandomMissionConfig::min_alt);
    random("max_alt", Schema::Number("m", 0.0, 1e4, "highest altitude above the start"), &RandomMissionConfig::max_alt);
    random("min_speed", Schema::Number("m/s", 0.05, 30.0, "lowest segment speed"), &RandomMissionConfig::min_speed);
    random("max_speed", Schema::Number("m/s", 0.05, 30.0, "highest segment speed"), &RandomMissionConfig::max_speed);
    random("max_hold_s", Schema::Number("s", 0.0, 3600.0, "longest hold per waypoint"), &RandomMissionConfig::max_hold_s);
    return f;
  }();
  return fields;
}

}  // namespace

config::Schema mission_schema() { return mission_fields().schema(); }

MissionConfig parse_mission(const YAML::Node& node, const std::string& file, const std::string& prefix) {
  const YAML::Node v = config::validate(node, mission_schema(), file, prefix);
  MissionConfig c = mission_fields().load(v);
  if (const YAML::Node list = v["waypoints"]) {
    for (const YAML::Node& w : list) {
      Waypoint wp;
      for (int i = 0; i < 3; ++i) wp.position[i] = w["position"][i].as<double>();
      wp.yaw = w["yaw"] ? w["yaw"].as<double>() : 0.0;
      wp.hold_s = w["hold_s"] ? w["hold_s"].as<double>() : 0.0;
      wp.speed = w["speed"] ? w["speed"].as<double>() : 0.0;
      c.waypoints.push_back(wp);
    }
  }

  // Checks across keys, located at the original node's line.
  if (c.type == MissionType::kWaypoints && c.waypoints.empty()) {
    throw config::ConfigError(file, line_of(node["waypoints"] ? node["waypoints"] : node),
                              join(prefix, "waypoints"), "a waypoints mission needs at least one waypoint");
  }
  const YAML::Node raw_random = node["random"];
  if (c.random.min_alt > c.random.max_alt) {
    throw config::ConfigError(file, line_of(raw_random ? raw_random : node), join(prefix, "random.min_alt"),
                              "must not exceed random.max_alt");
  }
  if (c.random.min_speed > c.random.max_speed) {
    throw config::ConfigError(file, line_of(raw_random ? raw_random : node), join(prefix, "random.min_speed"),
                              "must not exceed random.max_speed");
  }
  return c;
}

MissionPlanner::MissionPlanner(const MissionConfig& config, const Eigen::Vector3d& start, double start_yaw)
    : MissionPlanner(config, start, start_yaw, start.z()) {}

MissionPlanner::MissionPlanner(const MissionConfig& config, const Eigen::Vector3d& start, double start_yaw,
                               double ground_z)
    : config_(config), ground_z_(ground_z) {
  const Eigen::Vector3d ground(start.x(), start.y(), ground_z);
  if (!(config.cruise_speed > 0.0) || !(config.max_accel > 0.0) || !(config.takeoff_speed > 0.0) ||
      !(config.land_speed > 0.0)) {
    throw std::invalid_argument("MissionPlanner: cruise_speed, takeoff/land_speed and max_accel must be > 0");
  }
  Waypoint takeoff;
  takeoff.position = ground - Eigen::Vector3d(0.0, 0.0, config.altitude_m);
  takeoff.yaw = start_yaw;
  takeoff.speed = config.takeoff_speed;
  targets_.push_back(takeoff);
  if (config.type == MissionType::kWaypoints) {
    if (config.waypoints.empty()) throw std::invalid_argument("MissionPlanner: no waypoints");
    targets_.insert(targets_.end(), config.waypoints.begin(), config.waypoints.end());
  } else if (config.type == MissionType::kRandom) {
    const std::vector<Waypoint> drawn = draw_random_waypoints(config.random, ground);
    targets_.insert(targets_.end(), drawn.begin(), drawn.end());
  }

  // Take-off leg from the start itself (a pseudo-target with the start yaw).
  Waypoint origin;
  origin.position = start;
  origin.yaw = start_yaw;
  targets_.push_back(origin);  // temporarily last, so make_leg can index it
  const std::size_t origin_index = targets_.size() - 1;
  double t = 0.0;
  prefix_.push_back(make_leg(origin_index, 0, t));
  t += prefix_.back().duration();
  for (std::size_t i = 1; i + 1 < targets_.size(); ++i) {
    prefix_.push_back(make_leg(i - 1, i, t));
    t += prefix_.back().duration();
  }
  targets_.pop_back();
  prefix_duration_ = t;

  const std::size_t n = targets_.size() - 1;  // mission waypoints after the take-off point
  if (config.loop && n >= 1) {
    double tc = 0.0;
    cycle_.push_back(make_leg(n, 1, tc));
    tc += cycle_.back().duration();
    for (std::size_t i = 2; i <= n; ++i) {
      cycle_.push_back(make_leg(i - 1, i, tc));
      tc += cycle_.back().duration();
    }
    cycle_duration_ = tc;
    if (!(cycle_duration_ > 0.0)) cycle_.clear();  // one point, no hold: just hold it
  }
}

MissionPlanner::Leg MissionPlanner::make_leg(std::size_t from, std::size_t to, double t_start) const {
  const Waypoint& a = targets_[from];
  const Waypoint& b = targets_[to];
  Leg leg;
  leg.from = a.position;
  leg.t_start = t_start;
  leg.target = to;
  leg.yaw_from = a.yaw;
  leg.yaw_delta = wrap_pi(b.yaw - a.yaw);
  leg.t_hold = b.hold_s;
  const Eigen::Vector3d d = b.position - a.position;
  leg.length = d.norm();
  if (leg.length < 1e-9) return leg;  // turn on the spot: heading steps, then hold
  leg.direction = d / leg.length;
  leg.accel = config_.max_accel;
  // A descent onto the start's ground level: touch down at land_speed.
  leg.landing = b.position.z() >= ground_z_ - 1e-9 && d.z() > 0.0;
  if (leg.landing) {
    const double v = std::min(config_.land_speed, b.speed > 0.0 ? b.speed : config_.cruise_speed);
    const double d_accel = 0.5 * v * v / leg.accel;
    leg.peak_speed = leg.length >= d_accel ? v : std::sqrt(2.0 * leg.accel * leg.length);
    leg.t_accel = leg.peak_speed / leg.accel;
    leg.t_cruise = leg.length >= d_accel ? (leg.length - d_accel) / v : 0.0;
    leg.t_move = leg.t_accel + leg.t_cruise;  // no deceleration
    return leg;
  }
  const double v = b.speed > 0.0 ? b.speed : config_.cruise_speed;
  if (leg.length >= v * v / leg.accel) {  // trapezoid: reaches cruise speed
    leg.peak_speed = v;
    leg.t_accel = v / leg.accel;
    leg.t_cruise = (leg.length - v * leg.t_accel) / v;
  } else {  // triangle: turns round before cruise speed
    leg.peak_speed = std::sqrt(leg.length * leg.accel);
    leg.t_accel = leg.peak_speed / leg.accel;
  }
  leg.t_move = 2.0 * leg.t_accel + leg.t_cruise;
  return leg;
}

const MissionPlanner::Leg& MissionPlanner::leg_at(double t, double& tau) const noexcept {
  t = std::isfinite(t) ? std::max(t, 0.0) : 0.0;
  if (t < prefix_duration_ || cycle_.empty()) {
    for (const Leg& leg : prefix_) {
      if (t < leg.t_start + leg.duration()) {
        tau = t - leg.t_start;
        return leg;
      }
    }
    tau = prefix_.back().duration();  // after the last hold: hold the last target
    return prefix_.back();
  }
  const double tc = std::fmod(t - prefix_duration_, cycle_duration_);
  for (const Leg& leg : cycle_) {
    if (tc < leg.t_start + leg.duration()) {
      tau = tc - leg.t_start;
      return leg;
    }
  }
  tau = cycle_.back().duration();
  return cycle_.back();
}

Setpoint MissionPlanner::evaluate(const Leg& leg, double tau, const Waypoint& target) noexcept {
  double s = leg.length;  // distance along the leg [m]
  double v = 0.0;         // speed along it [m/s]
  double a = 0.0;         // acceleration along it [m/s^2]
  if (tau < leg.t_accel) {
    s = 0.5 * leg.accel * tau * tau;
    v = leg.accel * tau;
    a = leg.accel;
  } else if (tau < leg.t_accel + leg.t_cruise) {
    s = 0.5 * leg.accel * leg.t_accel * leg.t_accel + leg.peak_speed * (tau - leg.t_accel);
    v = leg.peak_speed;
  } else if (tau < leg.t_move && !leg.landing) {
    const double left = leg.t_move - tau;
    s = leg.length - 0.5 * leg.accel * left * left;
    v = leg.accel * left;
    a = -leg.accel;
  }
  Setpoint sp;
  if (leg.length < 1e-9) {
    sp.position = target.position;
    sp.yaw = wrap_pi(target.yaw);
    return sp;
  }
  sp.position = leg.from + leg.direction * s;
  sp.velocity = leg.direction * v;
  sp.acceleration = leg.direction * a;
  sp.yaw = wrap_pi(leg.yaw_from + leg.yaw_delta * std::clamp(s / leg.length, 0.0, 1.0));
  if (tau >= leg.t_move) {
    sp.position = target.position;  // exactly, during the hold
    // On the ground: keep asking for the touchdown descent, which the ground stops.
    if (leg.landing) sp.velocity = Eigen::Vector3d(0.0, 0.0, leg.peak_speed);
  }
  return sp;
}

Setpoint MissionPlanner::setpoint(double t) const noexcept {
  double tau = 0.0;
  const Leg& leg = leg_at(t, tau);
  return evaluate(leg, tau, targets_[leg.target]);
}

bool MissionPlanner::done(double t) const noexcept { return cycle_.empty() && t >= prefix_duration_; }

std::size_t MissionPlanner::waypoint_index(double t) const noexcept {
  double tau = 0.0;
  return leg_at(t, tau).target;
}

}  // namespace rotorguard::control
