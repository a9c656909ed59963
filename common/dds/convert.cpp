#include "dds/convert.hpp"

namespace rotorguard::dds {

// The IDL enums and the physics' list their values in the same order.
static_assert(static_cast<int>(rotorguard::CONDITION_FAILURE) == static_cast<int>(dynamics::FaultCondition::kFailure) &&
              static_cast<int>(rotorguard::CONDITION_LOSS_SIGNAL) == static_cast<int>(dynamics::FaultCondition::kLossSignal));

rotorguard::FlightPhase to_idl(dynamics::Phase p) noexcept {
  switch (p) {
    case dynamics::Phase::kLanded: return rotorguard::PHASE_LANDED;
    case dynamics::Phase::kAirborne: return rotorguard::PHASE_AIRBORNE;
    case dynamics::Phase::kCrashed: return rotorguard::PHASE_CRASHED;
    case dynamics::Phase::kFinished: return rotorguard::PHASE_FINISHED;
  }
  return rotorguard::PHASE_LANDED;
}

dynamics::Phase from_idl(rotorguard::FlightPhase p) noexcept {
  switch (p) {
    case rotorguard::PHASE_LANDED: return dynamics::Phase::kLanded;
    case rotorguard::PHASE_AIRBORNE: return dynamics::Phase::kAirborne;
    case rotorguard::PHASE_CRASHED: return dynamics::Phase::kCrashed;
    case rotorguard::PHASE_FINISHED: return dynamics::Phase::kFinished;
  }
  return dynamics::Phase::kLanded;
}

void fill(rotorguard::VehicleState& out, const dynamics::RigidBodyState& s) noexcept {
  out.position({s.position.x(), s.position.y(), s.position.z()});
  out.velocity({s.velocity.x(), s.velocity.y(), s.velocity.z()});
  out.attitude({s.attitude.w(), s.attitude.x(), s.attitude.y(), s.attitude.z()});
  out.angular_velocity({s.angular_velocity.x(), s.angular_velocity.y(), s.angular_velocity.z()});
  out.rotor_speed(s.rotor_speed);
  out.phase(to_idl(s.phase));
  out.battery_voltage(s.battery_voltage);
  out.battery_current(s.battery_current);
  out.wind_velocity({s.wind.x(), s.wind.y(), s.wind.z()});
}

dynamics::RigidBodyState from_idl(const rotorguard::VehicleState& s) {
  dynamics::RigidBodyState r;
  r.position = {s.position()[0], s.position()[1], s.position()[2]};
  r.velocity = {s.velocity()[0], s.velocity()[1], s.velocity()[2]};
  r.attitude = Eigen::Quaterniond(s.attitude()[0], s.attitude()[1], s.attitude()[2], s.attitude()[3]);
  r.angular_velocity = {s.angular_velocity()[0], s.angular_velocity()[1], s.angular_velocity()[2]};
  r.rotor_speed = s.rotor_speed();
  r.phase = from_idl(s.phase());
  r.battery_voltage = s.battery_voltage();
  r.battery_current = s.battery_current();
  r.wind = {s.wind_velocity()[0], s.wind_velocity()[1], s.wind_velocity()[2]};
  return r;
}

rotorguard::FaultCommand to_idl(const dynamics::RotorFault& f, std::uint32_t vehicle_id, std::uint32_t event_id) {
  rotorguard::FaultCommand c;
  c.vehicle_id(vehicle_id);
  c.event_id(event_id);
  c.condition(static_cast<rotorguard::FaultCondition>(static_cast<int>(f.condition)));
  c.rotor(static_cast<std::uint8_t>(f.rotor));
  c.severity(f.severity);
  c.onset_ns(to_ns(f.onset_s));
  c.duration_ns(to_ns(f.duration_s));
  c.ramp_s(f.ramp_s);
  c.vibration_force(f.vibration_force);
  c.dropout_mean_s(f.dropout_mean_s);
  c.seed(f.seed);
  return c;
}

dynamics::RotorFault from_idl(const rotorguard::FaultCommand& c) {
  dynamics::RotorFault f;
  f.condition = static_cast<dynamics::FaultCondition>(static_cast<int>(c.condition()));
  f.rotor = c.rotor();
  f.severity = c.severity();
  f.onset_s = to_s(c.onset_ns());
  f.duration_s = to_s(c.duration_ns());
  f.ramp_s = c.ramp_s();
  f.vibration_force = c.vibration_force();
  f.dropout_mean_s = c.dropout_mean_s();
  f.seed = c.seed();
  return f;
}

rotorguard::WindCommand to_idl(const dynamics::WindParams& w, std::uint32_t vehicle_id, std::uint32_t event_id,
                               double at_s) {
  rotorguard::WindCommand c;
  c.vehicle_id(vehicle_id);
  c.event_id(event_id);
  c.at_ns(to_ns(at_s));
  c.speed(w.speed);
  c.direction(w.direction);
  c.turbulence_w20(w.turbulence_w20);
  for (const auto& g : w.gusts) {
    rotorguard::Gust x;
    x.onset(g.onset);
    x.duration(g.duration);
    x.amplitude(g.amplitude);
    x.direction(g.direction);
    x.down(g.down);
    c.gusts().push_back(x);
  }
  return c;
}

dynamics::WindParams from_idl(const rotorguard::WindCommand& c) {
  dynamics::WindParams w;
  w.speed = c.speed();
  w.direction = c.direction();
  w.turbulence_w20 = c.turbulence_w20();
  for (const rotorguard::Gust& g : c.gusts()) {
    w.gusts.push_back({g.onset(), g.duration(), g.amplitude(), g.direction(), g.down()});
  }
  return w;
}

}  // namespace rotorguard::dds
