// rotorguard-inference on an autopilot's own IMU topic, as real processes
// over DDS: PX4's sensor_combined as its uXRCE-DDS agent writes it
// (rt/<ns>/fmu/out/sensor_combined, px4_msgs::msg::dds_::SensorCombined_),
// from a Fast DDS test publisher and from a Cyclone DDS one, and ArduPilot's
// AP_DDS IMU (rt/ap/imu/experimental/data, sensor_msgs::msg::dds_::Imu_).
// Each replays one failure flight flown at the start with the real plant,
// controller, fault injector and recorder in lockstep, with the autopilot's
// timing: PX4's microseconds since a boot long before, isolated samples
// lost (a step of two periods), the gyro clipped at its range and flagged;
// ArduPilot's UTC stamps and REP 103's FLU frame. The service must name the
// failed rotor in its Detection and in its FaultStatus (PX4's
// motor_failure_mask) within kCatchMs of the onset, and never before it.
#include <gtest/gtest.h>

#include <SQLiteCpp/SQLiteCpp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "dds/participant.hpp"
#include "dds/types.hpp"
#include "dds/foreign_types.hpp"
#include "cnn/network.hpp"
#include "dataset/dataset.hpp"
#include "labels/labels.hpp"
#include "inference/engine.hpp"
#include "inference/inference_node.hpp"
#include "model/model_file.hpp"
#include "model/network_json.hpp"
#include "fleet.hpp"
#include "process.hpp"
#include "run_configs.hpp"
#include "shm_clean.hpp"
#include "recording/streams.hpp"

namespace rotorguard::testing {
namespace {

using inference::CommandIn;
using inference::Engine;
using inference::EngineOptions;
using inference::ImuIn;

// Each autopilot's stream: its IMU pipeline in the plant (config/imu/), the
// stream's rate and the shipped model for it, and the domain its flight is
// flown in. A 500 Hz model for the rate mismatch.
struct Profile {
  const char* pipeline;
  double imu_rate_hz;
  std::string model;
  int domain;
};
const Profile kPx4{"px4", 250.0, source("config/models/px4-250.rgm"), 100};
const std::string k500HzModel = source("config/models/default.rgm");

// The flight: hover at 5 m, rotor 2 fails at 7 s (it crashes soon after).
constexpr int kRotor = 2;
constexpr double kOnsetS = 7.0;
constexpr double kReplayFromS = kOnsetS - 3.0;  // a receptive field (1.14 s) and nominal flight before the onset
constexpr double kCatchMs = 400;  // failure's hold is 30 ms (100 ms until 2026-12-25); the shipped model named it within ~110 ms here then

constexpr std::uint64_t kPx4BootUs = 987'654'321;  // PX4 started this long before the flight's t = 0
constexpr std::int32_t kUtcS = 1'767'225'600;       // ArduPilot's clock at the flight's t = 0: 2026-01-01 UTC
constexpr int kDropEvery = 37;                      // one sample in 37 lost: a step of two periods
// The gyro's range: 500 deg/s (8.7 rad/s), a range some IMUs are set to,
// so that the spin after the failure clips in this short flight (the Iris
// yaws up to 11.5 rad/s before it hits the ground; 2000 deg/s would not
// clip). PX4 holds a clipped axis at the range and flags it.
const double kGyroRange = 500.0 * 3.14159265358979323846 / 180.0;

struct Row {
  std::uint64_t stamp_ns;
  double gyro[3], accel[3];
};

struct Flight {
  std::vector<Row> rows;  // from kReplayFromS to the end (the crash)
  std::uint64_t onset_ns = 0;
  std::string recording;  // the whole flight, as the recorder wrote it
};

// Flown once per profile for the whole binary, in its own domain.
Flight fly(const Profile& profile) {
    static TempDir dir;
    const int domain = profile.domain;
    ShmCleanup clean(domain);
    const std::string d = std::to_string(domain);
    const std::string scenario = dir.file(
        "scenario.yaml", "name: rotor2-failure\nevents:\n  - {vehicle: 1, fault: {condition: failure, rotor: " +
                             std::to_string(kRotor) + ", severity: 1.0, onset: " + std::to_string(kOnsetS) + "}}\n");
    std::string plant = plant_yaml(kOnsetS + 3.0, 1, 11, 30);
    plant += "imu_rate: " + std::to_string(profile.imu_rate_hz) + "\n";
    plant += "imu_pipeline: " + source(std::string("config/imu/") + profile.pipeline + ".yaml") + "\n";
    const std::string plant_cfg = dir.file(std::string(profile.pipeline) + "-plant.yaml", plant);
    const std::string ctl_cfg = dir.file("controller.yaml", controller_yaml());
    const std::string rec = dir.path(std::string(profile.pipeline) + "-flight.sqlite");
    {
      Child injector({bin("rotorguard-fault-injector"), "--scenario", scenario, "--domain", d}, dir.path(std::string(profile.pipeline) + "-injector.log"));
      Child recorder({bin("rotorguard-recorder"), "--out", rec, "--domain", d}, dir.path(std::string(profile.pipeline) + "-recorder.log"));
      Child controller({bin("rotorguard-controller"), "--config", ctl_cfg, "--domain", d, "--log-level", "warn"},
                       dir.path(std::string(profile.pipeline) + "-controller.log"));
      Child plant_p({bin("rotorguard-plant"), "--config", plant_cfg, "--domain", d, "--status-period", "0",
                     "--wait-recorders", "1", "--wait-injector"},
                    dir.path(std::string(profile.pipeline) + "-plant.log"));
      const ExitStatus st = plant_p.wait(std::chrono::seconds(180));
      if (st.code != 0) throw std::runtime_error("the flight failed: " + plant_p.log());
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
      recorder.signal(SIGINT);
      recorder.wait(std::chrono::seconds(30));
      controller.signal(SIGTERM);
      injector.signal(SIGTERM);
    }
    Flight out;
    out.onset_ns = static_cast<std::uint64_t>(kOnsetS * 1e9);
    out.recording = rec;
    SQLite::Database db(rec, SQLite::OPEN_READONLY);
    rotorguard::recording::expand_streams(db);
    SQLite::Statement q(db,
                        "SELECT stamp_ns, gyro_x, gyro_y, gyro_z, accel_x, accel_y, accel_z FROM imu WHERE flight = 1 "
                        "AND stamp_ns >= ? ORDER BY seq");
    q.bind(1, static_cast<std::int64_t>(kReplayFromS * 1e9));
    while (q.executeStep()) {
      Row r;
      r.stamp_ns = static_cast<std::uint64_t>(q.getColumn(0).getInt64());
      for (int i = 0; i < 3; ++i) r.gyro[i] = q.getColumn(1 + i).getDouble(), r.accel[i] = q.getColumn(4 + i).getDouble();
      out.rows.push_back(r);
    }
    return out;
}
const Flight& flight(const Profile& profile) {
  static std::map<std::string, Flight> flights;
  auto it = flights.find(profile.pipeline);
  if (it == flights.end()) it = flights.emplace(profile.pipeline, fly(profile)).first;
  return it->second;
}

// PX4's view of the flight, as its uXRCE-DDS client would forward it: packed
// records (the Cyclone writer reads them from a file).
#pragma pack(push, 1)
struct Px4Record {
  std::uint64_t timestamp_us;
  float gyro[3];
  float accel[3];
  std::uint8_t gyro_clipping;
  std::uint8_t accel_clipping;
};
#pragma pack(pop)
static_assert(sizeof(Px4Record) == 34, "the Cyclone writer's record layout");

struct Px4Stream {
  std::vector<Px4Record> records;
  std::size_t dropped = 0, clipped = 0;
};

Px4Stream px4_stream(const Flight& f) {
  Px4Stream s;
  for (std::size_t i = 0; i < f.rows.size(); ++i) {
    if (i > 100 && i % kDropEvery == 0) {  // lost before DDS: PX4's stamps step two periods there
      ++s.dropped;
      continue;
    }
    const Row& r = f.rows[i];
    Px4Record x{};
    x.timestamp_us = kPx4BootUs + r.stamp_ns / 1000;
    for (int a = 0; a < 3; ++a) {
      const double g = std::clamp(r.gyro[a], -kGyroRange, kGyroRange);
      if (g != r.gyro[a]) x.gyro_clipping |= std::uint8_t(1 << a);  // CLIPPING_X, _Y, _Z
      x.gyro[a] = float(g);
      x.accel[a] = float(r.accel[a]);
    }
    s.clipped += x.gyro_clipping != 0;
    s.records.push_back(x);
  }
  return s;
}

// What the service published, as the test's participant saw it.
struct Seen {
  std::mutex m;
  std::vector<rotorguard::Detection> detections;
  std::vector<rotorguard::FaultStatus> statuses;
  rotorguard::InferenceHealth health;
  bool any_health = false;
};

// The test participant's Fast DDS profiles: one process loads one set, so
// every test here uses this file (a best-effort writer, as the uXRCE-DDS
// agent's and AP_DDS's).
const std::string& test_profiles() {
  static TempDir dir;
  static const std::string file = dir.file("writers.xml", R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <data_writer profile_name="autopilot_writer">
      <qos><reliability><kind>BEST_EFFORT</kind></reliability><durability><kind>VOLATILE</kind></durability></qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>5</depth></historyQos></topic>
    </data_writer>
  </profiles>
</dds>
)");
  return file;
}

dds::ParticipantOptions test_participant(int domain, const std::string& name) {
  dds::ParticipantOptions po;
  po.domain_id = domain;
  po.name = name;
  po.profiles_file = test_profiles();
  return po;
}

// The service's readers of detections, fault statuses and health in `p`.
struct Listeners {
  std::unique_ptr<dds::Reader<rotorguard::Detection>> detections;
  std::unique_ptr<dds::Reader<rotorguard::FaultStatus>> statuses;
  std::unique_ptr<dds::Reader<rotorguard::InferenceHealth>> health;
};
Listeners listen(dds::Participant& p, Seen& seen) {
  Listeners l;
  l.detections = p.reader<rotorguard::Detection>(
      dds::stream::kDetection, dds::profile::kStreamReaderReliable,
      [&seen](const rotorguard::Detection& d, const dds::fdds::SampleInfo&) {
        std::lock_guard<std::mutex> lock(seen.m);
        seen.detections.push_back(d);
      });
  l.statuses = p.reader<rotorguard::FaultStatus>(
      dds::stream::kFaultStatus, dds::profile::kLatchedReader,
      [&seen](const rotorguard::FaultStatus& s, const dds::fdds::SampleInfo&) {
        std::lock_guard<std::mutex> lock(seen.m);
        seen.statuses.push_back(s);
      });
  l.health = p.reader<rotorguard::InferenceHealth>(
      dds::stream::kInferenceHealth, dds::profile::kLatchedReader,
      [&seen](const rotorguard::InferenceHealth& h, const dds::fdds::SampleInfo&) {
        std::lock_guard<std::mutex> lock(seen.m);
        seen.health = h, seen.any_health = true;
      });
  return l;
}

// Each sample at its stamp's offset from the first, in real time.
template <class Write>
void pace(std::size_t n, const std::function<std::uint64_t(std::size_t)>& stamp_ns, Write write) {
  const auto t0 = std::chrono::steady_clock::now() + std::chrono::milliseconds(200);
  for (std::size_t i = 0; i < n; ++i) {
    std::this_thread::sleep_until(t0 + std::chrono::nanoseconds(stamp_ns(i) - stamp_ns(0)));
    write(i);
  }
}

// Waits (30 s at most) until the health counts `samples` in and the
// detections stopped coming.
void settle(Seen& seen, std::uint64_t samples) {
  dds::wait_until(
      [&] {
        std::lock_guard<std::mutex> lock(seen.m);
        return seen.any_health && seen.health.samples_in() + seen.health.lost_upstream() >= samples;
      },
      std::chrono::seconds(30));
  std::size_t before = 0;
  for (int i = 0; i < 50; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    std::lock_guard<std::mutex> lock(seen.m);
    if (seen.detections.size() == before && i > 1) break;
    before = seen.detections.size();
  }
}

// The verdict: vehicle `vehicle`'s detections and fault statuses name rotor
// kRotor's failure within kCatchMs of the onset (`onset_ns` on the source's
// clock) and nothing before it; the statuses' timestamp is the source's
// microseconds.
void expect_caught(Seen& seen, std::uint32_t vehicle, std::uint64_t first_ns, std::uint64_t onset_ns) {
  std::lock_guard<std::mutex> lock(seen.m);
  ASSERT_FALSE(seen.detections.empty());
  std::uint64_t alarm_ns = 0, mask_ns = 0, first = ~0ull;
  int ready = 0;
  for (const auto& d : seen.detections) {
    EXPECT_EQ(d.vehicle_id(), vehicle);
    first = std::min<std::uint64_t>(first, d.stamp_ns());
    ready += d.state() != rotorguard::DETECTION_WARMING_UP;
    if (d.state() != rotorguard::DETECTION_ALARM) continue;
    EXPECT_GE(d.stamp_ns(), onset_ns) << "an alarm before the onset";
    if (alarm_ns == 0) {
      alarm_ns = d.stamp_ns();
      EXPECT_EQ(d.alarm_condition(), rotorguard::CONDITION_FAILURE);
      EXPECT_EQ(d.alarm_rotor(), kRotor);
    }
  }
  EXPECT_EQ(first, first_ns) << "the detections keep the source's stamps";
  EXPECT_GT(ready, 500) << "the window filled and ran (no restarts)";
  ASSERT_GT(alarm_ns, 0u) << "no alarm";
  EXPECT_LE(double(alarm_ns - onset_ns) * 1e-6, kCatchMs);
  std::uint64_t last_periodic = 0;
  for (const auto& s : seen.statuses) {
    EXPECT_EQ(s.vehicle_id(), vehicle);
    EXPECT_EQ(s.timestamp(), s.stamp_ns() / 1000);
    if (s.motor_failure_mask() != 0) {
      EXPECT_GE(s.stamp_ns(), onset_ns);
      EXPECT_EQ(s.motor_failure_mask(), 1u << (kRotor - 1)) << "PX4's bit i for motor i+1";
      EXPECT_EQ(s.rotor_condition()[kRotor - 1], rotorguard::CONDITION_FAILURE);
      if (mask_ns == 0) mask_ns = s.stamp_ns();
    }
    if (!s.changed()) {
      if (last_periodic) {
        EXPECT_GE(s.stamp_ns() - last_periodic, 99'000'000u);
      }
      last_periodic = s.stamp_ns();
    }
  }
  ASSERT_GT(mask_ns, 0u) << "no FaultStatus with the motor in motor_failure_mask";
  std::printf("vehicle %u: alarm %.1f ms after the onset, motor_failure_mask 0x%x %.1f ms after it; %zu detections, "
              "%zu fault statuses\n",
              vehicle, double(alarm_ns - onset_ns) * 1e-6, 1u << (kRotor - 1), double(mask_ns - onset_ns) * 1e-6,
              seen.detections.size(), seen.statuses.size());
  EXPECT_EQ(mask_ns, alarm_ns) << "the status changes with the alarm's first detection";
  EXPECT_GT(seen.statuses.size(), 10u);
}

// The service's counters against what was written: `written` samples,
// `clipped` of them flagged. Best effort may lose samples in DDS on a loaded
// machine (a reader's side of the match still pending at the start, a
// receive thread starved): a loss between two samples that arrived is
// counted as lost upstream, and with none the counts are exact (no window
// restart, every clipped sample counted). Losses beyond 2% fail.
void expect_counted(const rotorguard::InferenceHealth& h, std::size_t written, std::size_t clipped) {
  const std::size_t in = h.samples_in();
  ASSERT_LE(in, written);
  const std::size_t lost_in_dds = written - in;
  std::printf("written %zu, in %llu, lost upstream %llu, window restarts %llu, clipped %llu of %zu\n", written,
              static_cast<unsigned long long>(in), static_cast<unsigned long long>(h.lost_upstream()),
              static_cast<unsigned long long>(h.window_resets()), static_cast<unsigned long long>(h.clipped()), clipped);
  EXPECT_LE(lost_in_dds, written / 50) << "best effort lost more than 2%";
  EXPECT_LE(h.lost_upstream(), lost_in_dds) << "a counted loss is a sample that did not arrive";
  EXPECT_LE(h.clipped(), clipped);
  EXPECT_GE(h.clipped() + lost_in_dds, clipped) << "every clipped sample that arrived is counted";
  if (lost_in_dds == 0) {
    EXPECT_EQ(h.lost_upstream(), 0u);
    EXPECT_EQ(h.window_resets(), 0u);
    EXPECT_EQ(h.clipped(), clipped);
  } else {
    EXPECT_LE(h.window_resets(), lost_in_dds);
  }
}

// PX4 over Fast DDS: namespace uav_2, found by discovery, is vehicle 2.
TEST(AutopilotInput, Px4SensorCombinedOverFastDds) {
  const Flight& f = flight(kPx4);
  ASSERT_GT(f.rows.size(), 1000u);
  const Px4Stream px4 = px4_stream(f);
  const int domain = 101;
  ShmCleanup clean(domain);
  TempDir dir;
  // No --model: the shipped model for the stream's measured rate.
  Fleet fleet(dir, domain);
  Child& inference = fleet.start("rotorguard-inference", {"--source", "px4", "--health-period", "0.2",
                         "--forget-after", "60"}, "inference");
  Seen seen;
  {
    Listeners l;  // destroyed after the participant, whose readers call it
    auto owner = std::make_unique<dds::Participant>(test_participant(domain, "px4-agent"));
    dds::Participant& p = *owner;
    l = listen(p, seen);
    auto w = p.writer_absolute<px4_msgs::msg::dds_::SensorCombined_>("rt/uav_2/fmu/out/sensor_combined",
                                                                     "autopilot_writer");
    ASSERT_TRUE(dds::wait_until([&] { return w.matched() >= 1 && l.detections->matched() >= 1; },
                                std::chrono::seconds(30)))
        << inference.log();
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the reader's side of the match
    pace(px4.records.size(), [&](std::size_t i) { return px4.records[i].timestamp_us * 1000; },
         [&](std::size_t i) {
           const Px4Record& r = px4.records[i];
           px4_msgs::msg::dds_::SensorCombined_ s;
           s.timestamp(r.timestamp_us);
           s.gyro_rad({r.gyro[0], r.gyro[1], r.gyro[2]});
           s.accelerometer_m_s2({r.accel[0], r.accel[1], r.accel[2]});
           s.gyro_integral_dt(4000);  // [us] IMU_INTEG_RATE 250
           s.accelerometer_integral_dt(4000);
           s.gyro_clipping(r.gyro_clipping);
           w.write(s);
         });
    settle(seen, px4.records.size());
  }
  inference.signal(SIGINT);
  ASSERT_EQ(inference.wait(std::chrono::seconds(20)).code, 0) << inference.log();
  const std::string log = inference.log();
  EXPECT_NE(log.find("vehicle 2: rt/uav_2/fmu/out/sensor_combined (namespace uav_2)"), std::string::npos) << log;
  // Measured on PX4's jittered stamps (up to 50 us early): about 250 Hz.
  EXPECT_NE(log.find("the stream is at 2"), std::string::npos) << log;
  EXPECT_NE(log.find("Hz (measured over the first 65 samples of vehicle 2): the shipped model " + kPx4.model +
                     ", trained at 250.00 Hz"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find(kPx4.model + ": 21 classes"), std::string::npos) << log;
  expect_caught(seen, 2, px4.records.front().timestamp_us * 1000, (kPx4BootUs + f.onset_ns / 1000) * 1000);
  std::lock_guard<std::mutex> lock(seen.m);
  const rotorguard::InferenceHealth& h = seen.health;
  EXPECT_EQ(h.dropped_implausible() + h.dropped_out_of_order() + h.dropped_duplicate(), 0u);
  EXPECT_GT(px4.clipped, 50u);
  expect_counted(h, px4.records.size(), px4.clipped);
  if (h.samples_in() == px4.records.size()) {
    // Nothing lost by DDS: each sample lost before it is filled in.
    EXPECT_NE(log.find(std::to_string(px4.dropped) + " filled in, " + std::to_string(px4.clipped) + " clipped"),
              std::string::npos)
        << log;
  }
}

// A small streamable network at 250 Hz on the IMU, the vibration products
// and the motor commands, random weights: what the service does with PX4's
// actuator_motors is the same whatever the weights.
model::ModelFile commands_model_250() {
  const cnn::NetworkSpec spec{cnn::LayerSpec::conv1d(8, 3, 1), cnn::LayerSpec::relu(), cnn::LayerSpec::conv1d(8, 3, 2),
                              cnn::LayerSpec::relu(), cnn::LayerSpec::last_step(), cnn::LayerSpec::dense()};
  dataset::WindowSpec w;
  w.window = 32;
  w.vibration_products = true;
  w.motor_commands = true;
  model::ModelFile m;
  m.architecture = model::to_json(spec);
  m.channel_names = dataset::channel_names(w);
  m.channels = static_cast<int>(m.channel_names.size());
  m.window = w.window;
  m.imu_rate_hz = 250;
  m.class_names = labels::label_names();
  for (int c = 0; c < m.channels; ++c) {
    m.mean.push_back(c == 5 ? -9.8f : c >= 10 ? 0.5f : 0.0f);
    m.stddev.push_back(c < 6 ? 0.5f : c >= 10 ? 0.1f : 0.05f);
  }
  cnn::Network net(spec, m.channels, m.window, m.outputs(), 17);
  m.parameters = net.flat_parameters();
  for (const auto& q : net.parameters()) m.parameter_shapes.emplace_back(q.name, q.shape);
  return m;
}

// PX4 with its actuator_motors published (dds_topics.yaml): a model that
// reads the motor commands pairs each sensor_combined sample with the
// actuator_motors that answers it (timestamp_sample), the namespace's own;
// the detections are the engine's on the same samples and commands in
// process, every command taken, none late.
TEST(AutopilotInput, Px4ActuatorMotorsFeedAModelThatReadsTheMotorCommands) {
  const int domain = 104;
  ShmCleanup clean(domain);
  TempDir dir;
  const model::ModelFile m = commands_model_250();
  const std::string model_path = dir.path("commands-250.rgm");
  model::save(model_path, m);
  // --command-wait at its most (128 ms at 250 Hz): a loaded machine's late command still meets its sample.
  Fleet fleet(dir, domain);
  Child& inference = fleet.start("rotorguard-inference", {"--source", "px4", "--model", model_path, "--imu-rate",
                         "250", "--health-period", "0.2", "--forget-after", "60", "--arm", "always", "--command-wait",
                         "32"}, "inference");
  constexpr std::uint64_t kBootUs = 987'654'321;
  constexpr std::size_t kSamples = 750;  // 3 s at 250 Hz
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.2);
  std::vector<ImuIn> samples;
  std::vector<CommandIn> commands;
  for (std::size_t k = 0; k < kSamples; ++k) {
    ImuIn s;
    s.vehicle_id = 3;
    s.stamp_ns = (kBootUs + 4000 * k) * 1000;
    for (int a = 0; a < 3; ++a) {
      s.gyro[a] = double(float(noise(rng)));
      s.force[a] = double(float((a == 2 ? -9.81 : 0.0) + noise(rng)));
    }
    samples.push_back(s);
    CommandIn c;
    c.vehicle_id = 3;
    c.stamp_ns = s.stamp_ns;
    for (int r = 0; r < 4; ++r) c.u[r] = float(0.5 + 0.2 * std::sin(0.05 * double(k) + r));
    commands.push_back(c);
  }
  Seen seen;
  {
    Listeners l;  // destroyed after the participant, whose readers call it
    auto owner = std::make_unique<dds::Participant>(test_participant(domain, "px4-agent"));
    dds::Participant& p = *owner;
    l = listen(p, seen);
    auto imu = p.writer_absolute<px4_msgs::msg::dds_::SensorCombined_>("rt/uav_3/fmu/out/sensor_combined",
                                                                       "autopilot_writer");
    auto motors = p.writer_absolute<px4_msgs::msg::dds_::ActuatorMotors_>("rt/uav_3/fmu/out/actuator_motors",
                                                                          "autopilot_writer");
    ASSERT_TRUE(dds::wait_until(
        [&] { return imu.matched() >= 1 && motors.matched() >= 1 && l.detections->matched() >= 1; },
        std::chrono::seconds(30)))
        << inference.log();
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the readers' side of the match
    pace(kSamples, [&](std::size_t i) { return samples[i].stamp_ns; },
         [&](std::size_t i) {
           px4_msgs::msg::dds_::SensorCombined_ s;
           s.timestamp(samples[i].stamp_ns / 1000);
           s.gyro_rad({float(samples[i].gyro[0]), float(samples[i].gyro[1]), float(samples[i].gyro[2])});
           s.accelerometer_m_s2({float(samples[i].force[0]), float(samples[i].force[1]), float(samples[i].force[2])});
           s.gyro_integral_dt(4000);
           s.accelerometer_integral_dt(4000);
           imu.write(s);
           // The allocator's answer to that gyro sample, about 300 us later.
           px4_msgs::msg::dds_::ActuatorMotors_ a;
           a.timestamp(samples[i].stamp_ns / 1000 + 300);
           a.timestamp_sample(samples[i].stamp_ns / 1000);
           std::array<float, 12> control;
           control.fill(std::numeric_limits<float>::quiet_NaN());  // the unused outputs: disarmed
           for (int r = 0; r < 4; ++r) control[std::size_t(r)] = commands[i].u[r];
           a.control(control);
           motors.write(a);
         });
    settle(seen, kSamples);
  }
  inference.signal(SIGINT);
  ASSERT_EQ(inference.wait(std::chrono::seconds(20)).code, 0) << inference.log();
  const std::string log = inference.log();
  EXPECT_NE(log.find("vehicle 3: rt/uav_3/fmu/out/sensor_combined (namespace uav_3)"), std::string::npos) << log;
  std::lock_guard<std::mutex> lock(seen.m);
  const rotorguard::InferenceHealth& h = seen.health;
  std::printf("samples in %llu, commands %llu, late %llu, dropped %llu, detections %zu\n",
              static_cast<unsigned long long>(h.samples_in()), static_cast<unsigned long long>(h.motor_commands()),
              static_cast<unsigned long long>(h.commands_late()), static_cast<unsigned long long>(h.commands_dropped()),
              seen.detections.size());
  if (h.samples_in() < kSamples || h.motor_commands() < kSamples) {
    // Best effort lost a sample on the way: the pairing below needs them all.
    EXPECT_GE(h.samples_in() + h.motor_commands(), 2 * kSamples - kSamples / 50) << "best effort lost more than 2%";
    GTEST_SKIP() << "DDS lost " << kSamples - h.samples_in() << " IMU samples and " << kSamples - h.motor_commands()
                 << " commands on the way; the exact comparison needs all";
  }
  EXPECT_EQ(h.commands_late(), 0u);
  EXPECT_EQ(h.commands_dropped(), 0u);
  // In process: the same samples and commands, each command after its sample.
  EngineOptions eo;
  eo.imu_rate_hz = 250;
  eo.fill_max = 2;  // the service's default for a foreign source
  eo.arm_in_air_only = false;
  Engine engine(m, model_path, eo);
  std::map<std::uint64_t, std::vector<float>> expected;
  inference::DetectionRecord d;
  bool out = false;
  for (std::size_t k = 0; k < kSamples; ++k) {
    engine.process(samples[k], 0, d);
    engine.command(commands[k], 0);
    while (engine.release(0, d, out)) {
      if (out) expected[d.stamp_ns] = std::vector<float>(d.probabilities.begin(), d.probabilities.begin() + 21);
    }
  }
  ASSERT_EQ(expected.size(), kSamples);
  std::size_t compared = 0;
  double worst = 0;
  for (const auto& live : seen.detections) {
    EXPECT_EQ(live.vehicle_id(), 3u);
    const auto it = expected.find(live.stamp_ns());
    ASSERT_NE(it, expected.end()) << live.stamp_ns();
    for (std::size_t j = 0; j < 21; ++j) worst = std::max(worst, double(std::abs(it->second[j] - live.probabilities()[j])));
    ++compared;
  }
  EXPECT_EQ(compared, kSamples);
  EXPECT_LT(worst, 1e-6);
}

// rotorguard-replay of the flight's recording, as PX4's uXRCE-DDS client
// would publish it (rt/fmu/out/sensor_combined, best effort, us stamps), at
// twice real time: the live service, started without --model, catches the
// failure as it does on the test's own publisher.
TEST(AutopilotInput, ARecordingReplayedAsPx4IsCaught) {
  const Flight& f = flight(kPx4);
  const int domain = 105;
  ShmCleanup clean(domain);
  TempDir dir;
  Fleet fleet(dir, domain);
  Child& inference = fleet.start("rotorguard-inference", {"--source", "px4", "--health-period", "0.2",
                         "--forget-after", "60"}, "inference");
  Seen seen;
  std::uint64_t samples = 0, first_ns = 0;
  {
    SQLite::Database db(f.recording, SQLite::OPEN_READONLY);
    rotorguard::recording::expand_streams(db);
    samples = static_cast<std::uint64_t>(db.execAndGet("SELECT count(*) FROM imu WHERE flight = 1").getInt64());
    first_ns = static_cast<std::uint64_t>(db.execAndGet("SELECT min(stamp_ns) FROM imu WHERE flight = 1").getInt64()) / 1000 * 1000;
  }
  {
    Listeners l;  // destroyed after the participant, whose readers call it
    auto p = std::make_unique<dds::Participant>(test_participant(domain, "replay-watcher"));
    l = listen(*p, seen);
    ASSERT_TRUE(dds::wait_until([&] { return l.detections->matched() >= 1; }, std::chrono::seconds(30))) << inference.log();
    Child& replay = fleet.start("rotorguard-replay", {f.recording, "--as", "px4", "--speed", "2"}, "replay");
    const ExitStatus st = replay.wait(std::chrono::seconds(60));
    ASSERT_EQ(st.code, 0) << replay.log();
    EXPECT_NE(replay.log().find("replayed " + std::to_string(samples) + " of " + std::to_string(samples) + " samples"),
              std::string::npos)
        << replay.log();
    EXPECT_NE(replay.log().find("on rt/fmu/out/sensor_combined at 2x real time"), std::string::npos) << replay.log();
    settle(seen, samples);
  }
  inference.signal(SIGINT);
  ASSERT_EQ(inference.wait(std::chrono::seconds(20)).code, 0) << inference.log();
  EXPECT_NE(inference.log().find("vehicle 1: rt/fmu/out/sensor_combined (no namespace)"), std::string::npos)
      << inference.log();
  expect_caught(seen, 1, first_ns, f.onset_ns);
}

// The RflyMAD PX4 logs of ../shared/data (rotor 1 lost at hover; the onsets
// its README gives), each replayed by rotorguard-replay as PX4 publishes
// sensor_combined and vehicle_land_detected, at twice real time, into the live
// service without --model or --imu-rate, best-effort losses filled in (--fill-max 8;
// the SIL logs' lost samples, 8 ms
// steps among the 4 ms ones, are measured as 250 Hz): an alarm names rotor 1
// within a second of the onset, and none comes before it: on the ground and
// in the take-off the arm gate holds alarms off (GROUNDED).
TEST(AutopilotInput, TheSharedPx4LogsReplayedIntoTheLiveServiceNameTheFailedRotor) {
  const std::filesystem::path data = std::filesystem::path("..") / "shared" / "data" / "px4-rflymad";
  if (!std::filesystem::is_directory(data)) GTEST_SKIP() << data << " is absent: no real PX4 log replayed";
  const std::pair<const char*, double> logs[] = {{"TestCase_1_1000000000.ulg", 34.216},
                                                 {"TestCase_1_2000000000.ulg", 58.041},
                                                 {"TestCase_2_1000000001.ulg", 35.188},
                                                 {"TestCase_3_2000000002.ulg", 54.365}};
  int domain = 106;
  for (const auto& [name, onset_s] : logs) {
    SCOPED_TRACE(name);
    ShmCleanup clean(domain);
    TempDir dir;
    // --fill-max 8: best effort loses a few samples in a row now and then
    // (6 of 5,204 in one run here); a window restart then costs a 1.1 s
    // warm-up, and TestCase_3's vehicle hits the ground 2.5 s after the onset.
    Fleet fleet(dir, domain);
    Child& inference = fleet.start("rotorguard-inference", {"--source", "px4", "--fill-max", "8", "--health-period",
                           "0.2", "--forget-after", "60"}, "inference");
    Seen seen;
    {
      // The participant goes before its listeners (its readers' callbacks
      // end with it): the service still publishes when this block ends.
      Listeners l;  // destroyed after the participant
      auto p = std::make_unique<dds::Participant>(test_participant(domain, "replay-watcher"));
      l = listen(*p, seen);
      ASSERT_TRUE(dds::wait_until([&] { return l.detections->matched() >= 1; }, std::chrono::seconds(30)));
      Child& replay = fleet.start("rotorguard-replay", {(data / name).string(), "--as", "px4", "--speed", "2"},
                          "replay");
      ASSERT_EQ(replay.wait(std::chrono::seconds(90)).code, 0) << replay.log();
      std::this_thread::sleep_for(std::chrono::seconds(2));
    }
    inference.signal(SIGINT);
    ASSERT_EQ(inference.wait(std::chrono::seconds(20)).code, 0) << inference.log();
    const auto onset_ns = static_cast<std::uint64_t>(onset_s * 1e9);
    std::uint64_t caught_ns = 0;
    int before = 0, grounded = 0;
    std::lock_guard<std::mutex> lock(seen.m);
    ASSERT_FALSE(seen.detections.empty());
    for (const auto& d : seen.detections) {
      grounded += d.state() == rotorguard::DETECTION_GROUNDED;
      if (d.state() != rotorguard::DETECTION_ALARM) continue;
      if (d.stamp_ns() < onset_ns) {
        ++before;
      } else if (caught_ns == 0 && d.alarm_rotor() == 1) {
        caught_ns = d.stamp_ns();
      }
    }
    ASSERT_GT(caught_ns, 0u) << "no alarm names rotor 1 after the onset; health: " << seen.health.samples_in()
                             << " samples in, " << seen.health.lost_upstream() << " lost upstream, "
                             << seen.health.window_resets() << " window restarts, "
                             << seen.health.dropped_out_of_order() << " out of order\n" << inference.log();
    EXPECT_LE(double(caught_ns - onset_ns) * 1e-6, 1000.0);
    EXPECT_EQ(before, 0) << "alarms before the onset";
    EXPECT_GT(grounded, 0) << "the land detector was not heard: " << inference.log();
    EXPECT_NE(inference.log().find("px4-250.rgm"), std::string::npos) << inference.log();
    std::printf("%s: rotor 1 alarmed %.0f ms after the onset; %d alarm windows before it, %d grounded; %llu samples "
                "in, %llu lost upstream, %llu window restarts\n",
                name, double(caught_ns - onset_ns) * 1e-6, before, grounded,
                (unsigned long long)seen.health.samples_in(), (unsigned long long)seen.health.lost_upstream(),
                (unsigned long long)seen.health.window_resets());
    ++domain;
  }
}

// ArduPilot's AP_DDS IMU over Fast DDS: no namespace (--vehicle-id 5), UTC
// stamps, REP 103's FLU (frame_id base_link): the service turns it to FRD.
TEST(AutopilotInput, ArdupilotImuInFluWithUtcStamps) {
  // The PX4 flight and model: this is the ArduPilot input path (topic, type,
  // frame, stamps), not the ArduPilot model, which is scored offline.
  const Flight& f = flight(kPx4);
  const int domain = 102;
  ShmCleanup clean(domain);
  TempDir dir;
  Fleet fleet(dir, domain);
  Child& inference = fleet.start("rotorguard-inference", {"--source", "ardupilot", "--model", kPx4.model,
                         "--vehicle-id", "5", "--health-period", "0.2", "--forget-after", "60"}, "inference");
  Seen seen;
  const auto utc_ns = [&](std::size_t i) { return std::uint64_t(kUtcS) * 1'000'000'000ull + f.rows[i].stamp_ns; };
  {
    Listeners l;  // destroyed after the participant, whose readers call it
    auto owner = std::make_unique<dds::Participant>(test_participant(domain, "ardupilot-agent"));
    dds::Participant& p = *owner;
    l = listen(p, seen);
    auto w = p.writer_absolute<sensor_msgs::msg::dds_::Imu_>("rt/ap/imu/experimental/data", "autopilot_writer");
    ASSERT_TRUE(dds::wait_until([&] { return w.matched() >= 1 && l.detections->matched() >= 1; },
                                std::chrono::seconds(30)))
        << inference.log();
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    pace(f.rows.size(), utc_ns, [&](std::size_t i) {
      const Row& r = f.rows[i];
      sensor_msgs::msg::dds_::Imu_ m;
      const std::uint64_t t = utc_ns(i);
      m.header().stamp().sec(std::int32_t(t / 1'000'000'000ull));
      m.header().stamp().nanosec(std::uint32_t(t % 1'000'000'000ull));
      m.header().frame_id("base_link");
      m.orientation().w(1.0);
      m.orientation_covariance()[0] = -1;
      // FRD to REP 103's FLU: y and z turn over (the service turns them back).
      m.angular_velocity().x(r.gyro[0]);
      m.angular_velocity().y(-r.gyro[1]);
      m.angular_velocity().z(-r.gyro[2]);
      m.linear_acceleration().x(r.accel[0]);
      m.linear_acceleration().y(-r.accel[1]);
      m.linear_acceleration().z(-r.accel[2]);  // +9.81 up at rest
      m.angular_velocity_covariance()[0] = -1;
      m.linear_acceleration_covariance()[0] = -1;
      w.write(m);
    });
    settle(seen, f.rows.size());
  }
  inference.signal(SIGINT);
  ASSERT_EQ(inference.wait(std::chrono::seconds(20)).code, 0) << inference.log();
  const std::string log = inference.log();
  EXPECT_NE(log.find("vehicle 5: rt/ap/imu/experimental/data (no namespace)"), std::string::npos) << log;
  expect_caught(seen, 5, utc_ns(0), std::uint64_t(kUtcS) * 1'000'000'000ull + f.onset_ns);
  std::lock_guard<std::mutex> lock(seen.m);
  EXPECT_EQ(seen.health.dropped_implausible(), 0u);
  expect_counted(seen.health, f.rows.size(), 0);
}

// The same PX4 stream from Cyclone DDS (idlc's code of the same IDL, ddsc)
// over UDP with unicast discovery only (Cyclone's peer 127.0.0.1, no
// multicast; the service answers at the locators Cyclone announced), to the
// service on UDP alone (config/dds/one-host-udp.xml: Cyclone has no shared
// memory in common with Fast DDS): it reads it as it reads Fast DDS's;
// namespace px4_3 is vehicle 3. (Cyclone bound to lo does not work with Fast
// DDS's defaults: Fast DDS announces its host's interface addresses, which
// Cyclone on lo refuses as "no unicast address".)
TEST(AutopilotInput, Px4SensorCombinedFromCycloneDds) {
#ifndef ROTORGUARD_CYCLONE_WRITER
  GTEST_SKIP() << "Cyclone DDS (cyclonedds-dev) was not found at configure time";
#else
  const Flight& f = flight(kPx4);
  const Px4Stream px4 = px4_stream(f);
  const int domain = 103;
  ShmCleanup clean(domain);
  TempDir dir;
  const std::string records = dir.path("px4.records");
  {
    std::ofstream out(records, std::ios::binary);
    out.write(reinterpret_cast<const char*>(px4.records.data()),
              std::streamsize(px4.records.size() * sizeof(Px4Record)));
  }
  const std::string cyclone_uri =
      "CYCLONEDDS_URI=<CycloneDDS><Domain Id=\"any\"><General><AllowMulticast>false</AllowMulticast></General>"
      "<Discovery><ParticipantIndex>auto</ParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers>"
      "</Discovery></Domain></CycloneDDS>";
  Fleet fleet(dir, domain);
  Child& inference = fleet.start("rotorguard-inference", {"--source", "px4", "--model", kPx4.model, "--dds-profiles",
                         source("config/dds/one-host-udp.xml"), "--health-period", "0.2", "--forget-after", "60"},
                         "inference");
  Seen seen;
  {
    Listeners l;  // destroyed after the participant, whose readers call it
    auto owner = std::make_unique<dds::Participant>(test_participant(domain, "cyclone-test-reader"));
    dds::Participant& p = *owner;
    l = listen(p, seen);
    ASSERT_TRUE(dds::wait_until([&] { return l.detections->matched() >= 1; }, std::chrono::seconds(30)))
        << inference.log();
    Child writer({ROTORGUARD_CYCLONE_WRITER, std::to_string(domain), "rt/px4_3/fmu/out/sensor_combined", records},
                 dir.path("cyclone.log"), {cyclone_uri});
    const ExitStatus st = writer.wait(std::chrono::seconds(90));
    ASSERT_EQ(st.code, 0) << writer.log() << inference.log();
    settle(seen, px4.records.size());
  }
  inference.signal(SIGINT);
  ASSERT_EQ(inference.wait(std::chrono::seconds(20)).code, 0) << inference.log();
  const std::string log = inference.log();
  EXPECT_NE(log.find("vehicle 3: rt/px4_3/fmu/out/sensor_combined (namespace px4_3)"), std::string::npos) << log;
  expect_caught(seen, 3, px4.records.front().timestamp_us * 1000, (kPx4BootUs + f.onset_ns / 1000) * 1000);
  std::lock_guard<std::mutex> lock(seen.m);
  expect_counted(seen.health, px4.records.size(), px4.clipped);
#endif
}

// A model for another rate than the stream's is refused with both rates and
// what to run instead, as every bad input is: exit status 1 and one message.
// Here a 250 Hz PX4 stream (4 ms steps) and the 500 Hz model: the message
// names the shipped 250 Hz one.
TEST(AutopilotInput, ARateMismatchIsRefusedWithWhatToRunInstead) {
  const int domain = 104;
  ShmCleanup clean(domain);
  TempDir dir;
  Fleet fleet(dir, domain);
  Child& inference = fleet.start("rotorguard-inference", {"--source", "px4", "--model", k500HzModel}, "inference");
  {
    dds::Participant p(test_participant(domain, "px4-agent-250"));
    auto w = p.writer_absolute<px4_msgs::msg::dds_::SensorCombined_>("rt/fmu/out/sensor_combined",
                                                                     "autopilot_writer");
    ASSERT_TRUE(dds::wait_until([&] { return w.matched() >= 1; }, std::chrono::seconds(30))) << inference.log();
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    for (std::uint64_t k = 0; k < 400 && !inference.wait(std::chrono::milliseconds(0)).exited; ++k) {
      px4_msgs::msg::dds_::SensorCombined_ s;
      s.timestamp(kPx4BootUs + k * 4000);
      s.accelerometer_m_s2({0.0f, 0.0f, -9.81f});
      w.write(s);
      std::this_thread::sleep_for(std::chrono::milliseconds(4));
    }
  }
  const ExitStatus st = inference.wait(std::chrono::seconds(20));
  EXPECT_EQ(st.code, 1) << inference.log();
  const std::string log = inference.log();
  EXPECT_NE(log.find(k500HzModel + ": trained on IMU samples at 500.000000 Hz; the stream is at 250.000000 Hz (measured "
                              "over the first 65 samples of vehicle 1): "),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("run the shipped model for 250 Hz instead: --model " + kPx4.model), std::string::npos) << log;
}

}  // namespace
}  // namespace rotorguard::testing
