// rotorguard-echo: subscribe to one rotorguard topic as any DDS tool would and
// print its samples (JSON lines) or per-vehicle counts.
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <string>
#include <thread>

#include "dds/types.hpp"
#include "util/app.hpp"

namespace rgdds = rotorguard::dds;

namespace {

struct Counts {
  std::mutex mu;
  std::map<std::uint32_t, std::uint64_t> per_vehicle;
  std::map<std::uint32_t, std::uint64_t> last_stamp;
  std::uint64_t out_of_order = 0;
};

// A string as a JSON string (quotes, backslashes and control characters
// escaped, invalid UTF-8 replaced), so that every line parses whatever text a
// sample carries.
std::string json_string(const std::string& s) {
  return nlohmann::json(s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

template <class T>
void print_json(const T&);
template <>
void print_json(const rotorguard::ImuSample& s) {
  std::printf("{\"vehicle_id\":%u,\"stamp_ns\":%llu,\"seq\":%llu,\"gyro\":[%.17g,%.17g,%.17g],\"specific_force\":[%.17g,%.17g,%.17g]}\n",
              s.vehicle_id(), static_cast<unsigned long long>(s.stamp_ns()), static_cast<unsigned long long>(s.seq()),
              s.gyro()[0], s.gyro()[1], s.gyro()[2], s.specific_force()[0], s.specific_force()[1], s.specific_force()[2]);
}
template <>
void print_json(const rotorguard::GroundTruth& s) {
  const auto& c = s.rotor_conditions();
  const auto& e = s.rotor_effectiveness();
  std::printf("{\"vehicle_id\":%u,\"stamp_ns\":%llu,\"seq\":%llu,\"condition\":%d,\"rotor\":%d,\"severity\":%.17g,"
              "\"rotor_conditions\":[%d,%d,%d,%d],\"rotor_effectiveness\":[%.17g,%.17g,%.17g,%.17g]}\n",
              s.vehicle_id(), static_cast<unsigned long long>(s.stamp_ns()), static_cast<unsigned long long>(s.seq()),
              static_cast<int>(s.condition()), static_cast<int>(s.rotor()), s.severity(), static_cast<int>(c[0]),
              static_cast<int>(c[1]), static_cast<int>(c[2]), static_cast<int>(c[3]), e[0], e[1], e[2], e[3]);
}
template <>
void print_json(const rotorguard::VehicleState& s) {
  std::printf("{\"vehicle_id\":%u,\"stamp_ns\":%llu,\"position\":[%.17g,%.17g,%.17g],\"velocity\":[%.17g,%.17g,%.17g],"
              "\"attitude\":[%.17g,%.17g,%.17g,%.17g],\"phase\":%d,\"battery_voltage\":%.17g,\"battery_current\":%.17g,"
              "\"wind_velocity\":[%.17g,%.17g,%.17g]}\n",
              s.vehicle_id(), static_cast<unsigned long long>(s.stamp_ns()), s.position()[0], s.position()[1],
              s.position()[2], s.velocity()[0], s.velocity()[1], s.velocity()[2], s.attitude()[0], s.attitude()[1],
              s.attitude()[2], s.attitude()[3], static_cast<int>(s.phase()), s.battery_voltage(), s.battery_current(),
              s.wind_velocity()[0], s.wind_velocity()[1], s.wind_velocity()[2]);
}
template <>
void print_json(const rotorguard::MotorCommand& s) {
  std::printf("{\"vehicle_id\":%u,\"stamp_ns\":%llu,\"command\":[%.17g,%.17g,%.17g,%.17g]}\n", s.vehicle_id(),
              static_cast<unsigned long long>(s.stamp_ns()), s.command()[0], s.command()[1], s.command()[2],
              s.command()[3]);
}
template <>
void print_json(const rotorguard::VehicleEvent& s) {
  std::printf("{\"vehicle_id\":%u,\"stamp_ns\":%llu,\"kind\":%d,\"impact_speed\":%.3f,\"detail\":%s}\n",
              s.vehicle_id(), static_cast<unsigned long long>(s.stamp_ns()), static_cast<int>(s.kind()),
              s.impact_speed(), json_string(s.detail()).c_str());
}
template <>
void print_json(const rotorguard::Setpoint& s) {
  std::printf("{\"vehicle_id\":%u,\"stamp_ns\":%llu,\"position\":[%.3f,%.3f,%.3f],\"yaw\":%.3f,\"waypoint\":%u}\n",
              s.vehicle_id(), static_cast<unsigned long long>(s.stamp_ns()), s.position()[0], s.position()[1],
              s.position()[2], s.yaw(), s.waypoint_index());
}
template <>
void print_json(const rotorguard::Mission& s) {
  std::printf("{\"vehicle_id\":%u,\"stamp_ns\":%llu,\"waypoints\":%zu}\n", s.vehicle_id(),
              static_cast<unsigned long long>(s.stamp_ns()), s.waypoints().size());
}

template <>
void print_json(const rotorguard::FaultCommand& s) {
  std::printf("{\"vehicle_id\":%u,\"event_id\":%u,\"condition\":%d,\"rotor\":%d,\"severity\":%.17g,\"onset_ns\":%llu,"
              "\"duration_ns\":%llu}\n",
              s.vehicle_id(), s.event_id(), static_cast<int>(s.condition()), static_cast<int>(s.rotor()), s.severity(),
              static_cast<unsigned long long>(s.onset_ns()), static_cast<unsigned long long>(s.duration_ns()));
}
template <>
void print_json(const rotorguard::GainCommand& s) {
  std::printf("{\"vehicle_id\":%u,\"event_id\":%u,\"at_ns\":%llu,\"name\":%s}\n", s.vehicle_id(), s.event_id(),
              static_cast<unsigned long long>(s.at_ns()), json_string(s.name()).c_str());
}
template <>
void print_json(const rotorguard::WindCommand& s) {
  std::printf("{\"vehicle_id\":%u,\"event_id\":%u,\"at_ns\":%llu,\"speed\":%.17g,\"direction\":%.17g,"
              "\"turbulence_w20\":%.17g,\"gusts\":%zu}\n",
              s.vehicle_id(), s.event_id(), static_cast<unsigned long long>(s.at_ns()), s.speed(), s.direction(),
              s.turbulence_w20(), s.gusts().size());
}
template <>
void print_json(const rotorguard::FlightInfo& s) {
  std::printf("{\"vehicle_id\":%u,\"plant_id\":%u,\"model\":%s,\"mass\":%.17g,\"payload\":%.17g,\"wind_speed\":%.17g,"
              "\"wind_direction\":%.17g,\"turbulence_w20\":%.17g,\"gusts\":%u,\"tag\":%s}\n",
              s.vehicle_id(), s.plant_id(), json_string(s.model()).c_str(), s.mass(), s.payload(), s.wind_speed(),
              s.wind_direction(), s.turbulence_w20(), s.gusts(), json_string(s.tag()).c_str());
}

template <>
void print_json(const rotorguard::Detection& s) {
  std::printf("{\"vehicle_id\":%u,\"stamp_ns\":%llu,\"seq\":%llu,\"condition\":%d,\"rotor\":%d,\"margin\":%.6g,"
              "\"state\":%d,\"alarm_condition\":%d,\"alarm_rotor\":%d,\"latency_ns\":%llu,\"probabilities\":[",
              s.vehicle_id(), static_cast<unsigned long long>(s.stamp_ns()), static_cast<unsigned long long>(s.seq()),
              static_cast<int>(s.condition()), static_cast<int>(s.rotor()), s.margin(), static_cast<int>(s.state()),
              static_cast<int>(s.alarm_condition()), static_cast<int>(s.alarm_rotor()),
              static_cast<unsigned long long>(s.latency_ns()));
  for (int k = 0; k < s.classes() && k < 21; ++k) std::printf("%s%.9g", k ? "," : "", s.probabilities()[std::size_t(k)]);
  const auto& c = s.rotor_conditions();
  std::printf("],\"rotor_conditions\":[%d,%d,%d,%d],\"rotor_effectiveness\":[", static_cast<int>(c[0]),
              static_cast<int>(c[1]), static_cast<int>(c[2]), static_cast<int>(c[3]));
  for (std::size_t r = 0; r < 4; ++r) {
    const float e = s.rotor_effectiveness()[r];
    if (std::isfinite(e)) std::printf("%s%.6g", r ? "," : "", e);
    else std::printf("%snull", r ? "," : "");  // not estimated (no per-rotor heads), or warming up
  }
  std::printf("]}\n");
}
template <>
void print_json(const rotorguard::InferenceHealth& s) {
  std::printf("{\"instance_id\":%u,\"wall_ns\":%llu,\"samples_in\":%llu,\"detections\":%llu,\"dropped_ring_full\":%llu,"
              "\"dropped_non_finite\":%llu,\"dropped_implausible\":%llu,\"dropped_duplicate\":%llu,"
              "\"dropped_out_of_order\":%llu,\"dropped_no_slot\":%llu,\"window_resets\":%llu,\"lost_upstream\":%llu,\"vehicles_forgotten\":%llu,"
              "\"vehicles\":%u,\"ring_capacity\":%u,\"ring_high_water\":%u,\"latency_p50_us\":%.6g,"
              "\"latency_p99_us\":%.6g,\"cnn_us_per_sample\":%.6g,\"clipped\":%llu,\"motor_commands\":%llu,"
              "\"commands_late\":%llu,\"commands_dropped\":%llu}\n",
              s.instance_id(), static_cast<unsigned long long>(s.wall_ns()),
              static_cast<unsigned long long>(s.samples_in()), static_cast<unsigned long long>(s.detections()),
              static_cast<unsigned long long>(s.dropped_ring_full()), static_cast<unsigned long long>(s.dropped_non_finite()),
              static_cast<unsigned long long>(s.dropped_implausible()), static_cast<unsigned long long>(s.dropped_duplicate()),
              static_cast<unsigned long long>(s.dropped_out_of_order()), static_cast<unsigned long long>(s.dropped_no_slot()),
              static_cast<unsigned long long>(s.window_resets()), static_cast<unsigned long long>(s.lost_upstream()),
              static_cast<unsigned long long>(s.vehicles_forgotten()),
              s.vehicles(), s.ring_capacity(), s.ring_high_water(), s.latency_p50_us(), s.latency_p99_us(),
              s.cnn_us_per_sample(), static_cast<unsigned long long>(s.clipped()),
              static_cast<unsigned long long>(s.motor_commands()), static_cast<unsigned long long>(s.commands_late()),
              static_cast<unsigned long long>(s.commands_dropped()));
}
// Enums as their numbers (FaultCondition, DetectionState), as for Detection;
// a confidence that is not finite as null. One printf per line.
template <>
void print_json(const rotorguard::FaultStatus& s) {
  std::string confidence;
  char buf[32];
  for (std::size_t k = 0; k < 4; ++k) {
    const float c = s.rotor_confidence()[k];
    if (k) confidence += ",";
    if (std::isfinite(c)) {
      std::snprintf(buf, sizeof buf, "%.9g", c);
      confidence += buf;
    } else {
      confidence += "null";
    }
  }
  std::printf("{\"vehicle_id\":%u,\"timestamp\":%llu,\"stamp_ns\":%llu,\"seq\":%llu,\"motor_failure_mask\":%u,"
              "\"rotor_condition\":[%d,%d,%d,%d],\"rotor_confidence\":[%s],\"state\":%d,\"alarm_condition\":%d,"
              "\"alarm_rotor\":%d,\"changed\":%s}\n",
              s.vehicle_id(), static_cast<unsigned long long>(s.timestamp()),
              static_cast<unsigned long long>(s.stamp_ns()), static_cast<unsigned long long>(s.seq()),
              static_cast<unsigned>(s.motor_failure_mask()), static_cast<int>(s.rotor_condition()[0]),
              static_cast<int>(s.rotor_condition()[1]), static_cast<int>(s.rotor_condition()[2]),
              static_cast<int>(s.rotor_condition()[3]), confidence.c_str(), static_cast<int>(s.state()),
              static_cast<int>(s.alarm_condition()), static_cast<int>(s.alarm_rotor()), s.changed() ? "true" : "false");
}
// Counted per vehicle by their key; health by instance.
std::uint32_t vehicle_of(const rotorguard::InferenceHealth& s) { return s.instance_id(); }
template <class T>
std::uint32_t vehicle_of(const T& s) { return s.vehicle_id(); }
// The stamp that orders a topic's samples (commands: when they act).
template <class T>
std::uint64_t stamp_of(const T& s) { return s.stamp_ns(); }
std::uint64_t stamp_of(const rotorguard::FaultCommand& s) { return s.onset_ns(); }
std::uint64_t stamp_of(const rotorguard::GainCommand& s) { return s.at_ns(); }
std::uint64_t stamp_of(const rotorguard::WindCommand& s) { return s.at_ns(); }
std::uint64_t stamp_of(const rotorguard::FlightInfo&) { return 0; }
std::uint64_t stamp_of(const rotorguard::InferenceHealth& s) { return s.wall_ns(); }

template <class T>
int echo(rgdds::Participant& p, const char* stream, const char* profile, bool count_only, double seconds) {
  Counts counts;
  auto reader = p.reader<T>(stream, profile, [&](const T& s, const rgdds::fdds::SampleInfo&) {
    if (!count_only) {
      print_json(s);
    }
    std::lock_guard<std::mutex> l(counts.mu);
    ++counts.per_vehicle[vehicle_of(s)];
    auto& last = counts.last_stamp[vehicle_of(s)];
    if (stamp_of(s) < last) ++counts.out_of_order;
    last = stamp_of(s);
  });
  const auto t0 = std::chrono::steady_clock::now();
  while (!rotorguard::util::stop_requested() &&
         (seconds <= 0 || std::chrono::steady_clock::now() - t0 < std::chrono::duration<double>(seconds))) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  p.raw()->delete_contained_entities();  // stop callbacks before `counts` goes away
  std::fflush(stdout);
  if (count_only) {
    std::lock_guard<std::mutex> l(counts.mu);
    std::uint64_t total = 0;
    for (const auto& [id, n] : counts.per_vehicle) {
      std::printf("vehicle %u: %llu samples\n", id, static_cast<unsigned long long>(n));
      total += n;
    }
    std::printf("total: %llu samples, %llu out of order\n", static_cast<unsigned long long>(total),
                static_cast<unsigned long long>(counts.out_of_order));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rotorguard-echo: print the samples of one rotorguard topic (one JSON object per line), or count "
               "them per vehicle. Subscribes like any other DDS tool."};
  rotorguard::util::CommonOptions common;
  rotorguard::util::add_common_options(app, common);
  std::string topic = "state";
  bool reliable = false, count_only = false;
  double seconds = 0;
  rgdds::ParticipantOptions options;
  app.add_option("topic", topic,
                 "Stream: imu, ground_truth, state, motor_command, setpoint, mission, vehicle_event, fault_command, "
                 "gain_command, wind_command, record/flight, detection, inference_health, fault_status")
      ->check(CLI::IsMember({"imu", "ground_truth", "state", "motor_command", "setpoint", "mission", "vehicle_event",
                             "fault_command", "gain_command", "wind_command", "record/flight", "detection",
                             "inference_health", "fault_status"}))
      ->capture_default_str();
  app.add_flag("--reliable", reliable, "Subscribe reliable (lossless in lockstep) instead of best effort");
  app.add_flag("--count", count_only, "Print per-vehicle counts at exit instead of every sample");
  app.add_option("--seconds", seconds, "Stop after this many wall seconds (0: on Ctrl-C)");
  std::string out;
  app.add_option("-o,--out", out, "Write the samples to this file instead of stdout");
  rotorguard::dds::add_dds_options(app, options);
  return rotorguard::util::run_main(app, argc, argv, [&] {
    rotorguard::util::init_logging("echo", common.log_level);
    rotorguard::util::install_stop_signals();
    if (!out.empty() && !std::freopen(out.c_str(), "w", stdout)) {
      throw std::runtime_error("cannot open '" + out + "' for writing");
    }
    rotorguard::dds::resolve_domain(options);
    options.name = "rotorguard-echo";
    rgdds::Participant p(options);
    const char* stream_profile =
        reliable ? rgdds::profile::kStreamReaderReliable : rgdds::profile::kStreamReaderBestEffort;
    if (topic == "imu") return echo<rotorguard::ImuSample>(p, rgdds::stream::kImu, stream_profile, count_only, seconds);
    if (topic == "detection")
      return echo<rotorguard::Detection>(p, rgdds::stream::kDetection, stream_profile, count_only, seconds);
    if (topic == "inference_health")
      return echo<rotorguard::InferenceHealth>(p, rgdds::stream::kInferenceHealth, rgdds::profile::kLatchedReader,
                                               count_only, seconds);
    if (topic == "fault_status")
      return echo<rotorguard::FaultStatus>(p, rgdds::stream::kFaultStatus, rgdds::profile::kLatchedReader, count_only,
                                           seconds);
    if (topic == "ground_truth")
      return echo<rotorguard::GroundTruth>(p, rgdds::stream::kGroundTruth, stream_profile, count_only, seconds);
    if (topic == "state") return echo<rotorguard::VehicleState>(p, rgdds::stream::kState, stream_profile, count_only, seconds);
    if (topic == "motor_command")
      return echo<rotorguard::MotorCommand>(p, rgdds::stream::kMotorCommand, rgdds::profile::kCommandReader, count_only, seconds);
    if (topic == "setpoint")
      return echo<rotorguard::Setpoint>(p, rgdds::stream::kSetpoint, rgdds::profile::kLatchedReader, count_only, seconds);
    if (topic == "mission")
      return echo<rotorguard::Mission>(p, rgdds::stream::kMission, rgdds::profile::kLatchedReader, count_only, seconds);
    if (topic == "fault_command")
      return echo<rotorguard::FaultCommand>(p, rgdds::stream::kFaultCommand, rgdds::profile::kLatchedReader, count_only, seconds);
    if (topic == "gain_command")
      return echo<rotorguard::GainCommand>(p, rgdds::stream::kGainCommand, rgdds::profile::kLatchedReader, count_only, seconds);
    if (topic == "wind_command")
      return echo<rotorguard::WindCommand>(p, rgdds::stream::kWindCommand, rgdds::profile::kLatchedReader, count_only, seconds);
    if (topic == "record/flight")
      return echo<rotorguard::FlightInfo>(p, rgdds::stream::kRecordFlight, rgdds::profile::kLatchedReader, count_only, seconds);
    return echo<rotorguard::VehicleEvent>(p, rgdds::stream::kVehicleEvent, rgdds::profile::kLatchedReader, count_only, seconds);
  });
}
