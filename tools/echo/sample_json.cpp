#include "sample_json.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>

namespace rotorguard::echo {
namespace {

Json number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

// The shortest decimal that reads back to the same float, as a double: 0.1f is
// written 0.1, not 0.10000000149011612.
Json number(float v) {
  if (!std::isfinite(v)) return nullptr;
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf - 1, v);
  *r.ptr = '\0';
  return std::strtod(buf, nullptr);
}

template <class T, std::size_t N>
Json numbers(const std::array<T, N>& a, std::size_t n = N) {
  Json out = Json::array();
  for (std::size_t i = 0; i < n && i < N; ++i) out.push_back(number(a[i]));
  return out;
}

template <class E, std::size_t N>
Json enums(const std::array<E, N>& a) {
  Json out = Json::array();
  for (const auto& e : a) out.push_back(static_cast<int>(e));
  return out;
}

}  // namespace

Json to_json(const ImuSample& s) {
  return {{"vehicle_id", s.vehicle_id()},     {"stamp_ns", s.stamp_ns()},
          {"seq", s.seq()},                   {"gyro", numbers(s.gyro())},
          {"specific_force", numbers(s.specific_force())}};
}

Json to_json(const ImuBatch& s) {
  Json imu = Json::array();
  for (const auto& sample : s.imu()) imu.push_back(to_json(sample));
  return {{"plant_id", s.plant_id()}, {"step", s.step()}, {"imu", std::move(imu)}};
}

Json to_json(const GroundTruth& s) {
  return {{"vehicle_id", s.vehicle_id()},
          {"stamp_ns", s.stamp_ns()},
          {"seq", s.seq()},
          {"condition", static_cast<int>(s.condition())},
          {"rotor", static_cast<int>(s.rotor())},
          {"severity", number(s.severity())},
          {"rotor_conditions", enums(s.rotor_conditions())},
          {"rotor_effectiveness", numbers(s.rotor_effectiveness())}};
}

Json to_json(const VehicleState& s) {
  return {{"vehicle_id", s.vehicle_id()},
          {"stamp_ns", s.stamp_ns()},
          {"position", numbers(s.position())},
          {"velocity", numbers(s.velocity())},
          {"attitude", numbers(s.attitude())},
          {"angular_velocity", numbers(s.angular_velocity())},
          {"rotor_speed", numbers(s.rotor_speed())},
          {"phase", static_cast<int>(s.phase())},
          {"battery_voltage", number(s.battery_voltage())},
          {"battery_current", number(s.battery_current())},
          {"wind_velocity", numbers(s.wind_velocity())}};
}

Json to_json(const MotorCommand& s) {
  return {{"vehicle_id", s.vehicle_id()}, {"stamp_ns", s.stamp_ns()}, {"command", numbers(s.command())}};
}

Json to_json(const VehicleEvent& s) {
  return {{"vehicle_id", s.vehicle_id()},
          {"stamp_ns", s.stamp_ns()},
          {"kind", static_cast<int>(s.kind())},
          {"impact_speed", number(s.impact_speed())},
          {"detail", s.detail()}};
}

Json to_json(const Setpoint& s) {
  return {{"vehicle_id", s.vehicle_id()},
          {"stamp_ns", s.stamp_ns()},
          {"position", numbers(s.position())},
          {"velocity", numbers(s.velocity())},
          {"acceleration", numbers(s.acceleration())},
          {"yaw", number(s.yaw())},
          {"waypoint", s.waypoint_index()}};
}

Json to_json(const Mission& s) {
  Json waypoints = Json::array();
  for (const auto& w : s.waypoints()) {
    waypoints.push_back({{"position", numbers(w.position())}, {"yaw", number(w.yaw())}, {"hold_s", number(w.hold_s())}});
  }
  return {{"vehicle_id", s.vehicle_id()},
          {"stamp_ns", s.stamp_ns()},
          {"cruise_speed", number(s.cruise_speed())},
          {"waypoints", std::move(waypoints)}};
}

Json to_json(const FaultCommand& s) {
  return {{"vehicle_id", s.vehicle_id()},
          {"event_id", s.event_id()},
          {"condition", static_cast<int>(s.condition())},
          {"rotor", static_cast<int>(s.rotor())},
          {"severity", number(s.severity())},
          {"onset_ns", s.onset_ns()},
          {"duration_ns", s.duration_ns()},
          {"ramp_s", number(s.ramp_s())},
          {"vibration_force", number(s.vibration_force())},
          {"dropout_mean_s", number(s.dropout_mean_s())},
          {"seed", s.seed()}};
}

Json to_json(const GainCommand& s) {
  return {{"vehicle_id", s.vehicle_id()},
          {"event_id", s.event_id()},
          {"at_ns", s.at_ns()},
          {"name", s.name()},
          {"gains_yaml", s.gains_yaml()}};
}

Json to_json(const WindCommand& s) {
  Json gusts = Json::array();
  for (const auto& g : s.gusts()) {
    gusts.push_back({{"onset", number(g.onset())},
                     {"duration", number(g.duration())},
                     {"amplitude", number(g.amplitude())},
                     {"direction", number(g.direction())},
                     {"down", number(g.down())}});
  }
  return {{"vehicle_id", s.vehicle_id()},
          {"event_id", s.event_id()},
          {"at_ns", s.at_ns()},
          {"speed", number(s.speed())},
          {"direction", number(s.direction())},
          {"turbulence_w20", number(s.turbulence_w20())},
          {"gusts", std::move(gusts)}};
}

Json to_json(const FlightInfo& s) {
  return {{"vehicle_id", s.vehicle_id()},
          {"plant_id", s.plant_id()},
          {"seed", s.seed()},
          {"model", s.model()},
          {"mass", number(s.mass())},
          {"payload", number(s.payload())},
          {"wind_speed", number(s.wind_speed())},
          {"wind_direction", number(s.wind_direction())},
          {"turbulence_w20", number(s.turbulence_w20())},
          {"gusts", s.gusts()},
          {"start_position", numbers(s.start_position())},
          {"duration", number(s.duration())},
          {"control_rate", number(s.control_rate())},
          {"imu_rate", number(s.imu_rate())},
          {"tag", s.tag()},
          {"vehicle", s.vehicle()}};
}

Json to_json(const Detection& s) {
  return {{"vehicle_id", s.vehicle_id()},
          {"stamp_ns", s.stamp_ns()},
          {"seq", s.seq()},
          {"condition", static_cast<int>(s.condition())},
          {"rotor", static_cast<int>(s.rotor())},
          {"margin", number(s.margin())},
          {"state", static_cast<int>(s.state())},
          {"alarm_condition", static_cast<int>(s.alarm_condition())},
          {"alarm_rotor", static_cast<int>(s.alarm_rotor())},
          {"latency_ns", s.latency_ns()},
          {"probabilities", numbers(s.probabilities(), s.classes())},
          {"rotor_conditions", enums(s.rotor_conditions())},
          // null: not estimated (no per-rotor heads), or warming up
          {"rotor_effectiveness", numbers(s.rotor_effectiveness())}};
}

Json to_json(const InferenceHealth& s) {
  return {{"instance_id", s.instance_id()},
          {"vehicle_ids", s.vehicle_ids()},
          {"wall_ns", s.wall_ns()},
          {"samples_in", s.samples_in()},
          {"detections", s.detections()},
          {"dropped_ring_full", s.dropped_ring_full()},
          {"dropped_non_finite", s.dropped_non_finite()},
          {"dropped_implausible", s.dropped_implausible()},
          {"dropped_duplicate", s.dropped_duplicate()},
          {"dropped_out_of_order", s.dropped_out_of_order()},
          {"dropped_no_slot", s.dropped_no_slot()},
          {"window_resets", s.window_resets()},
          {"lost_upstream", s.lost_upstream()},
          {"vehicles_forgotten", s.vehicles_forgotten()},
          {"vehicles", s.vehicles()},
          {"ring_capacity", s.ring_capacity()},
          {"ring_high_water", s.ring_high_water()},
          {"latency_p50_us", number(s.latency_p50_us())},
          {"latency_p99_us", number(s.latency_p99_us())},
          {"cnn_us_per_sample", number(s.cnn_us_per_sample())},
          {"clipped", s.clipped()},
          {"motor_commands", s.motor_commands()},
          {"commands_late", s.commands_late()},
          {"commands_dropped", s.commands_dropped()}};
}

Json to_json(const FaultStatus& s) {
  return {{"vehicle_id", s.vehicle_id()},
          {"timestamp", s.timestamp()},
          {"stamp_ns", s.stamp_ns()},
          {"seq", s.seq()},
          {"motor_failure_mask", s.motor_failure_mask()},
          {"rotor_condition", enums(s.rotor_condition())},
          {"rotor_confidence", numbers(s.rotor_confidence())},
          {"state", static_cast<int>(s.state())},
          {"alarm_condition", static_cast<int>(s.alarm_condition())},
          {"alarm_rotor", static_cast<int>(s.alarm_rotor())},
          {"changed", s.changed()}};
}

std::string dump_line(const Json& j) { return j.dump(-1, ' ', false, Json::error_handler_t::replace); }

}  // namespace rotorguard::echo
