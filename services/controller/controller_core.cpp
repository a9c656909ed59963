#include "controller/controller_core.hpp"

#include <algorithm>
#include <limits>

namespace rotorguard::controller {

ControllerCore::Vehicle::Vehicle(const ControllerConfig& cfg, const dynamics::VehicleParams& model,
                                 const control::MissionConfig& mission, const Eigen::Vector3d& start, double yaw,
                                 double ground_z, std::uint64_t t0)
    : controller(model, cfg.gains),
      estimator(model),
      planner(mission, start, yaw, ground_z),
      t0_ns(t0),
      last_stamp_ns(t0) {}

ControllerCore::ControllerCore(ControllerConfig config) : config_(std::move(config)) {}

ControllerCore::Vehicle& ControllerCore::vehicle_for(std::uint32_t id, std::uint64_t stamp_ns,
                                                     const dynamics::RigidBodyState& s, StepEvents& events) {
  auto it = vehicles_.find(id);
  if (it != vehicles_.end()) return *it->second;
  // First sight of a vehicle: its mission starts where and when it is now.
  auto found = config_.missions.find(id);
  control::MissionConfig mission = found != config_.missions.end() ? found->second : config_.default_mission;
  const Eigen::Vector3d& start = s.position;
  if (config_.waypoints_relative_to_start && mission.type == control::MissionType::kWaypoints) {
    for (auto& w : mission.waypoints) w.position += Eigen::Vector3d(start.x(), start.y(), 0.0);
  }
  const double yaw = dynamics::yaw_of(s.attitude);
  // Already in the air after the run's start (this controller took over from
  // one that stopped): the mission's altitudes count from the ground below,
  // not from here. A vehicle the plant spawns in the air (a campaign's
  // start_altitude) is first seen at stamp 0: its mission starts where it is.
  const bool taken_over = s.phase == dynamics::Phase::kAirborne && stamp_ns > 0;
  const double ground_z = taken_over ? 0.0 : start.z();
  const auto own = config_.vehicles.find(id);
  const dynamics::VehicleParams& model = own != config_.vehicles.end() ? own->second : config_.vehicle;
  auto v = std::make_unique<Vehicle>(config_, model, mission, start, yaw, ground_z, stamp_ns);
  Vehicle& ref = *v;
  if (auto early = early_gains_.find(id); early != early_gains_.end()) {
    ref.gain_switches = std::move(early->second);
    early_gains_.erase(early);
  }
  vehicles_.emplace(id, std::move(v));
  ++stats_.vehicles;
  events.new_vehicle = true;
  return ref;
}

std::optional<dynamics::MotorCommands> ControllerCore::step(std::uint32_t id, std::uint64_t stamp_ns,
                                                            const dynamics::RigidBodyState& s, StepEvents& events) {
  events = StepEvents{};
  if (s.phase == dynamics::Phase::kFinished || s.phase == dynamics::Phase::kCrashed) {
    auto it = vehicles_.find(id);
    if (it != vehicles_.end() && !it->second->done) {
      it->second->done = true;
      ++stats_.finished;
    }
    return std::nullopt;
  }
  Vehicle& v = vehicle_for(id, stamp_ns, s, events);
  if (v.done) return std::nullopt;
  // Due switches in time order; erased from the front only after use (no
  // allocation: the list shrinks in place).
  std::size_t due = 0;
  while (due < v.gain_switches.size() && v.gain_switches[due].first <= stamp_ns) {
    v.controller.set_gains(v.gain_switches[due].second);
    ++due;
  }
  if (due > 0) {
    v.switched_to = v.gain_switches[due - 1].second;
    events.switched = &v.switched_to;
    v.gain_switches.erase(v.gain_switches.begin(), v.gain_switches.begin() + static_cast<std::ptrdiff_t>(due));
  }
  const double dt = stamp_ns > v.last_stamp_ns ? static_cast<double>(stamp_ns - v.last_stamp_ns) * 1e-9
                                               : 1.0 / config_.control_rate_hz;
  v.last_stamp_ns = stamp_ns;
  // The rates of this state answer the thrusts asked at the last step; only
  // a controller that reacts reads the estimate.
  if (config_.fault_reaction && s.phase == dynamics::Phase::kAirborne) {
    v.estimator.update(s.angular_velocity, v.controller.status().mixer.rotor_thrust, dt);
  } else if (config_.fault_reaction) {
    v.estimator.reset();
  }
  if (!v.pending && v.alarm && v.controller.reaction().mode == control::ReactionMode::kReallocate) {
    // A re-allocation follows the estimate while its alarm stands.
    const control::Reaction& current = v.controller.reaction();
    const control::Reaction r = control::reaction_for(*v.alarm, current, own_estimate_for(v, *v.alarm));
    if (r != current) v.pending = r;
  }
  // Within kLostCheckS of the reaction: the estimator's model (a rigid body
  // under the asked thrusts) is not what a body spinning at 20 rad/s on
  // three rotors in wind does, and the check is for the first moments.
  constexpr double kLostCheckS = 0.5;
  if (!v.pending && v.alarm && !v.lost_rotor_checked &&
      v.controller.reaction().mode == control::ReactionMode::kRotorLost && v.landing &&
      static_cast<double>(stamp_ns - v.land_t0_ns) * 1e-9 < kLostCheckS) {
    const control::Reaction& current = v.controller.reaction();
    const int lost = lost_after_the_alarm(v, current.rotor);
    if (lost != current.rotor) {
      control::AlarmSummary a = *v.alarm;
      a.rotor = lost;
      v.alarm = a;
      v.lost_rotor_checked = true;
      v.estimator.restart();
      control::Reaction r = current;  // a lost rotor's reaction holds to touchdown: only its rotor changes
      r.rotor = lost;
      v.pending = r;
      ++stats_.rotor_corrections;
    }
  }
  if (v.pending) {
    const control::Reaction r = *v.pending;
    v.pending.reset();
    if (r != v.controller.reaction()) {
      v.controller.set_reaction(r);
      events.reaction = r;
      ++(r.mode == control::ReactionMode::kNone ? stats_.releases : stats_.reactions);
      // A reaction that lands starts a descent where the vehicle is; once
      // begun it goes on to touchdown, whatever comes later.
      if (r.lands() && !v.landing) {
        v.landing = true;
        v.land_from = s.position;
        v.land_t0_ns = stamp_ns;
      }
    }
  }
  const double t = static_cast<double>(stamp_ns - v.t0_ns) * 1e-9;
  control::Setpoint sp;
  if (v.landing) {
    // Straight down from where the reaction began, at the land speed, and on
    // below the ground: the plant's touchdown stops it.
    const double since = static_cast<double>(stamp_ns - v.land_t0_ns) * 1e-9;
    sp.position = v.land_from + Eigen::Vector3d(0.0, 0.0, config_.reaction_land_speed * since);
    sp.velocity = Eigen::Vector3d(0.0, 0.0, config_.reaction_land_speed);
    sp.yaw = dynamics::yaw_of(s.attitude);
  } else {
    sp = v.planner.setpoint(t);
    const std::size_t index = v.planner.waypoint_index(t);
    if (index != v.waypoint) {
      v.waypoint = index;
      events.waypoint = index;
      events.setpoint = sp;
    }
  }
  ++stats_.states;
  return v.controller.update(s, sp, dt);
}

int ControllerCore::isolate_lost_rotor(const Vehicle& v, int named) {
  // A complete failure's detection that names the wrong rotor loses the
  // vehicle: the mixer gives up a good rotor and goes on asking the lost one
  // (in the 880-flight campaign, 5 of 75 failures, all crashed, the detector
  // calling the rotor beside the lost one, left for right). The controller
  // sees the lost rotor too: over the last 50 ms it gave nothing of the
  // thrust asked of it. Where that clearly names another rotor (its recent
  // share under 0.3, the named one's over 0.7), that one is taken.
  constexpr double kLost = 0.3, kHealthy = 0.7;
  const double named_share = v.estimator.recent(named);
  if (!(named_share > kHealthy)) return named;
  int best = named;
  double lowest = kLost;
  for (int rotor = 1; rotor <= 4; ++rotor) {
    const double share = v.estimator.recent(rotor);
    if (rotor != named && share < lowest) lowest = share, best = rotor;
  }
  return best;
}

int ControllerCore::lost_after_the_alarm(const Vehicle& v, int given_up) {
  // At a failure alarm held only 30 ms the recent fit is half from before
  // the onset and cannot tell (isolate_lost_rotor rarely acts then); the
  // estimator restarts at the alarm, and from 2 kRecent after it (100 ms)
  // its fit is the rotors' since: a wrongly given-up rotor leaves the lost
  // one asked for thrust it does not give.
  // Only rotors asked for much thrust now are judged (half their top or
  // more): the rotor opposite the given-up one is held back while the body
  // spins up, and a rotor asked little has too little in the fit to tell
  // (a healthy one then read 0 as the body tumbled). A healthy vehicle
  // tumbling on two rotors asks the lost one for all and the others for
  // nothing: then the lost one alone is judged.
  constexpr double kLost = 0.3, kHealthy = 0.7, kAsked = 0.5;
  const auto& asked = v.controller.status().mixer.rotor_thrust;
  const auto judged = [&](int rotor) { return asked[std::size_t(rotor - 1)] >= kAsked * v.estimator.max_thrust(); };
  for (int rotor = 1; rotor <= 4; ++rotor) {
    if (rotor == given_up || !judged(rotor) || !(v.estimator.recent(rotor) < kLost)) continue;
    bool others_healthy = true;
    for (int other = 1; other <= 4; ++other) {
      if (other != given_up && other != rotor && judged(other)) others_healthy &= v.estimator.recent(other) > kHealthy;
    }
    if (others_healthy) return rotor;
  }
  return given_up;
}

void ControllerCore::alarm(std::uint32_t id, const control::AlarmSummary& alarm_in) {
  if (!config_.fault_reaction) return;
  auto it = vehicles_.find(id);
  if (it == vehicles_.end() || it->second->done) return;
  Vehicle& v = *it->second;
  control::AlarmSummary a = alarm_in;
  if (a.state == control::AlarmSummary::State::kAlarm && a.condition == control::kFailureCondition &&
      a.rotor >= 1 && a.rotor <= 4) {
    const int lost = isolate_lost_rotor(v, a.rotor);
    if (lost != a.rotor) {
      a.rotor = lost;
      ++stats_.rotor_corrections;
    }
    // What the rotors give from now on, for the check after the alarm.
    v.estimator.restart();
    v.lost_rotor_checked = false;
  }
  const control::Reaction& current = v.pending ? *v.pending : v.controller.reaction();
  if (control::names_weak_rotor(a) && (current.mode != control::ReactionMode::kReallocate || current.rotor != a.rotor)) {
    v.estimator.restart();  // what the rotor gives since this alarm
  }
  v.alarm = a;
  v.pending = control::reaction_for(a, current, own_estimate_for(v, a));
}

void ControllerCore::alarm_word(std::uint32_t id, std::uint64_t word) {
  if (!config_.fault_reaction || word == 0) return;
  auto it = vehicles_.find(id);
  if (it == vehicles_.end() || it->second->alarm_word == word) return;
  it->second->alarm_word = word;
  alarm(id, control::unpack(word));
}

double ControllerCore::own_estimate_for(const Vehicle& v, const control::AlarmSummary& a) {
  // A rotor that drops out now and then (loss of signal) has no steady share
  // to re-allocate to: followed, the estimate of its mean swung between 0.5
  // and 0.8 in a campaign flight, and the mixer was rebuilt with it about
  // every second. It keeps the detection's estimate or the condition's prior
  // (the same flights survived either way: the campaign of 880 gave the same
  // outcomes both ways).
  if (a.condition == control::kLossSignalCondition) return std::numeric_limits<double>::quiet_NaN();
  return v.estimator.estimate(a.rotor);
}

std::optional<double> ControllerCore::own_estimate(std::uint32_t id, int rotor) const {
  auto it = vehicles_.find(id);
  if (it == vehicles_.end()) return std::nullopt;
  return it->second->estimator.estimate(rotor);
}

std::optional<control::Reaction> ControllerCore::reaction_of(std::uint32_t id) const {
  auto it = vehicles_.find(id);
  if (it == vehicles_.end()) return std::nullopt;
  return it->second->controller.reaction();
}

void ControllerCore::insert(Schedule& list, std::uint64_t at_ns, control::ControllerGains gains) {
  list.emplace_back(at_ns, std::move(gains));
  std::stable_sort(list.begin(), list.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
}

void ControllerCore::schedule_gains(std::uint32_t id, std::uint64_t at_ns, control::ControllerGains gains) {
  auto it = vehicles_.find(id);
  insert(it != vehicles_.end() ? it->second->gain_switches : early_gains_[id], at_ns, std::move(gains));
}

std::optional<ControllerCore::MissionView> ControllerCore::mission_of(std::uint32_t id) const {
  auto it = vehicles_.find(id);
  if (it == vehicles_.end()) return std::nullopt;
  return MissionView{it->second->planner.targets(), it->second->t0_ns};
}

}  // namespace rotorguard::controller
