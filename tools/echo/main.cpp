// rotorguard-echo: subscribe to one rotorguard topic as any DDS tool would and
// print its samples (JSON lines) or per-vehicle counts.
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <type_traits>

#include "dds/types.hpp"
#include "sample_json.hpp"
#include "util/app.hpp"
#include "config/print_schema.hpp"

namespace rgdds = rotorguard::dds;

namespace {

struct Counts {
  std::mutex mu;
  std::map<std::uint32_t, std::uint64_t> per_vehicle;
  std::map<std::uint32_t, std::uint64_t> last_stamp;
  std::uint64_t out_of_order = 0;
};

// Counted per vehicle by their key; health by instance.
std::uint32_t vehicle_of(const rotorguard::InferenceHealth& s) { return s.instance_id(); }
std::uint32_t vehicle_of(const rotorguard::ImuBatch& s) { return s.plant_id(); }
template <class T>
const char* key_name() {
  if constexpr (std::is_same_v<T, rotorguard::ImuBatch>) return "plant";
  else if constexpr (std::is_same_v<T, rotorguard::InferenceHealth>) return "instance";
  else return "vehicle";
}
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
std::uint64_t stamp_of(const rotorguard::ImuBatch& s) { return s.step(); }

template <class T>
int echo(rgdds::Participant& p, const char* stream, const char* profile, bool count_only, double seconds) {
  Counts counts;
  auto reader = p.reader<T>(stream, profile, [&](const T& s, const rgdds::fdds::SampleInfo&) {
    if (!count_only) {
      const std::string line = rotorguard::echo::dump_line(rotorguard::echo::to_json(s)) + '\n';
      std::fwrite(line.data(), 1, line.size(), stdout);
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
      std::printf("%s %u: %llu samples\n", key_name<T>(), id, static_cast<unsigned long long>(n));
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
                 "Stream: imu, imu/batch (one sample per plant and step; counted per plant), ground_truth, state, motor_command, setpoint, mission, vehicle_event, fault_command, "
                 "gain_command, wind_command, record/flight, detection, inference_health, fault_status")
      ->check(CLI::IsMember({"imu", "imu/batch", "ground_truth", "state", "motor_command", "setpoint", "mission", "vehicle_event",
                             "fault_command", "gain_command", "wind_command", "record/flight", "detection",
                             "inference_health", "fault_status"}))
      ->capture_default_str();
  app.add_flag("--reliable", reliable, "Subscribe reliable (lossless in lockstep) instead of best effort");
  app.add_flag("--count", count_only, "Print per-vehicle counts at exit instead of every sample");
  app.add_option("--seconds", seconds, "Stop after this many wall seconds (0: on Ctrl-C)");
  std::string out;
  app.add_option("-o,--out", out, "Write the samples to this file instead of stdout");
  rotorguard::dds::add_dds_options(app, options);
  rotorguard::config::add_print_schema(app, "rotorguard-echo", {});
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
    if (topic == "imu/batch")
      return echo<rotorguard::ImuBatch>(p, rgdds::stream::kImuBatch, stream_profile, count_only, seconds);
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
