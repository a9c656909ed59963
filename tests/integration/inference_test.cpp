// rotorguard-inference as a real process over Fast DDS, beside the plant, the
// controller, the fault injector and the recorder, in lockstep, with the
// shipped streaming model (config/models/default.rgm).
#include <gtest/gtest.h>

#include <SQLiteCpp/SQLiteCpp.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <ostream>
#include <set>
#include <thread>
#include <sstream>
#include <string>
#include <vector>

#include "dds/participant.hpp"
#include "dds/types.hpp"
#include "fleet.hpp"
#include "process.hpp"
#include "run_configs.hpp"

namespace rotorguard::testing {
namespace {

const std::string kModel = source("config/models/default.rgm");

// A scripted abrupt fault on rotor 3 (40% at 8 s of 14 s): the live detector
// names it, rotor and all, within the offline evaluation's latency on the same
// recording, raises its alarm one hold later and never before the onset; the
// recorder stores a detection for every IMU sample; and the offline
// evaluation's probabilities are the live ones (within 1e-5).
// Either way in: one rotorguard/imu sample per IMU tick, or the plant's
// rotorguard/imu/batch of each step (--imu-batch); the detections are the same.
// And a model that reads the motor commands too (config/models/family-commands.rgm):
// the live service pairs each IMU sample with its command from
// rotorguard/motor_command as the training windows pair them from the
// recording, so its probabilities are the offline ones as well; and so do the
// three networks of config/models/family-commands-3.rgm, streamed as one.
struct LiveCase {
  const char* name;
  bool imu_batch;
  const char* model;
  bool step_or_ramp = false;  // its alarm may call the step a ramp once the step is out of sight
};
void PrintTo(const LiveCase& c, std::ostream* os) { *os << c.name << " (" << c.model << ")"; }
class LiveInference : public ::testing::TestWithParam<LiveCase> {};

TEST_P(LiveInference, CatchesAScriptedFaultAndAgreesWithTheOfflineEvaluation) {
  const bool imu_batch = GetParam().imu_batch;
  const std::string kModel = source(GetParam().model);
  const bool commands = kModel.find("commands") != std::string::npos;
  TempDir dir;
  const std::string d = "63";
  const std::string scenario = dir.file(
      "scenario.yaml", "name: rotor3\nevents:\n  - {vehicle: 1, fault: {condition: abrupt, rotor: 3, severity: 0.4, "
                       "onset: 8.0}}\n");
  const std::string plant_cfg = dir.file("plant.yaml", "duration: 14.0\npeer_timeout: 30\nvehicles:\n  - model: " +
                                                           source("config/vehicles/iris.yaml") + "\n");
  const std::string ctl_cfg = dir.file("controller.yaml", controller_yaml());
  const std::string rec = dir.path("run.sqlite");
  std::string inference_log, recorder_log;
  {
    Fleet fleet(dir, std::stoi(d));
    Child& injector = fleet.start("rotorguard-fault-injector", {"--scenario", scenario}, "injector");
    // Rows: the offline evaluation then reads the very values the live
    // service took; this compares the arithmetic, to 1e-5 (the compact
    // encoding's rounding of the IMU moved a probability by 1.4e-4 here).
    Child& recorder = fleet.recorder(rec, {"--encoding", "rows"});
    std::vector<std::string> inference_args{"--model", kModel, "--wait-detection-readers", "1", "--when-full", "wait"};
    if (imu_batch) inference_args.push_back("--imu-batch");
    Child& inference = fleet.start("rotorguard-inference", inference_args);
    // A model that reads the commands: the controller serves the plant once it hears them.
    Child& controller =
        fleet.controller(ctl_cfg, commands ? std::vector<std::string>{"--wait-command-readers", "1"} : std::vector<std::string>{});
    Child& plant = fleet.plant(plant_cfg, {"--wait-imu-readers", "1", "--wait-recorders", "1", "--wait-injector"});
    ASSERT_EQ(plant.wait(std::chrono::seconds(180)).code, 0) << plant.log();
    // The last detections are still on their way to the recorder.
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    inference.signal(SIGINT);
    EXPECT_EQ(inference.wait(std::chrono::seconds(20)).code, 0) << inference.log();
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    recorder.signal(SIGINT);
    EXPECT_EQ(recorder.wait(std::chrono::seconds(30)).code, 0) << recorder.log();
    controller.signal(SIGTERM);
    controller.wait(std::chrono::seconds(10));
    injector.signal(SIGTERM);
    injector.wait(std::chrono::seconds(10));
    inference_log = inference.log();
    recorder_log = recorder.log();
  }
  EXPECT_NE(inference_log.find(std::string("vehicle ids all from rotorguard/") + (imu_batch ? "imu/batch;" : "imu;")),
            std::string::npos)
      << inference_log;
  EXPECT_NE(inference_log.find("done: 7000 samples in, 7000 detections published (0 refused by DDS); dropped: ring "
                               "full 0, non-finite 0, implausible 0, duplicate 0, out of order 0, no slot 0; 0 window "
                               "restarts"),
            std::string::npos)
      << inference_log;

  if (commands) {
    // Every command of the run (one per control step, 250 Hz, and the last
    // state's), none late: the pairing the recording's is.
    EXPECT_NE(inference_log.find("motor commands: 3501 taken, 0 samples classified before theirs came, 0 dropped"),
              std::string::npos)
        << inference_log;
  }
  // Offline, the same model on the same recording, every window.
  Child eval({bin("rotorguard-eval"), "--model", kModel, "--data", rec, "--report", dir.path("report"), "--stride",
              "1", "--predictions", dir.path("offline.csv")},
             dir.path("eval.log"));
  ASSERT_EQ(eval.wait(std::chrono::seconds(120)).code, 0) << eval.log();
  std::ifstream metrics_file(dir.path("report/metrics.json"));
  const nlohmann::json metrics = nlohmann::json::parse(metrics_file);
  const nlohmann::json& abrupt = metrics["latency_ms"]["abrupt"];  // condition and rotor right, held 100 ms
  ASSERT_EQ(abrupt["n"], 1) << metrics.dump();
  ASSERT_EQ(abrupt["missed"], 0);
  const double eval_ms = abrupt["median"].get<double>();
  EXPECT_LE(eval_ms, 200.0);

  SQLite::Database db(rec, SQLite::OPEN_READONLY);
  EXPECT_EQ(db.execAndGet("SELECT count(*) FROM detections").getInt(), 7000) << recorder_log;
  const std::int64_t onset = 8'000'000'000;
  // The live service named the fault, rotor and all, no later than the
  // evaluation's latency (the first such window that then held).
  SQLite::Statement first(db,
                          "SELECT min(stamp_ns) FROM detections WHERE label = 'rotor 3 abrupt' AND stamp_ns >= ?");
  first.bind(1, onset);
  ASSERT_TRUE(first.executeStep());
  ASSERT_FALSE(first.getColumn(0).isNull()) << "never labelled rotor 3 abrupt";
  EXPECT_LE(double(first.getColumn(0).getInt64() - onset) * 1e-6, eval_ms + 1e-6);
  // Its alarm came one hold after a run of fault labels began: not before the
  // shortest (failure's 30 ms: the commands models call the step's first
  // windows a failure, and a run's shortest hold due fires it, named by the
  // run's majority), and not later than abrupt's 100 ms after the
  // evaluation's detection.
  SQLite::Statement alarm(db, "SELECT min(stamp_ns) FROM detections WHERE state = 'alarm'");
  ASSERT_TRUE(alarm.executeStep());
  ASSERT_FALSE(alarm.getColumn(0).isNull()) << "no alarm";
  const double alarm_ms = double(alarm.getColumn(0).getInt64() - onset) * 1e-6;
  EXPECT_GE(alarm_ms, 30.0);
  EXPECT_LE(alarm_ms, eval_ms + 100.0 + 1e-6);
  EXPECT_EQ(db.execAndGet("SELECT count(*) FROM detections WHERE state = 'alarm' AND stamp_ns < 8000000000").getInt(), 0);
  // The alarm names what most of its windows said: rotor 3 abrupt, from a
  // second after the onset to the end. A model may call the same rotor's
  // loss a stabilize once the step has left its receptive field (570
  // samples, 1.14 s: a finished ramp and a step then look alike), and its
  // alarm follow; the three-network model's does (GetParam().step_or_ramp):
  // then the alarm names rotor 3 abrupt from its raise until the onset is
  // out of sight, and rotor 3's abrupt or stabilize after it.
  if (!GetParam().step_or_ramp) {
    EXPECT_EQ(db.execAndGet("SELECT count(*) FROM detections WHERE stamp_ns > 9000000000 AND (state != 'alarm' OR "
                            "alarm != 'rotor 3 abrupt')")
                  .getInt(),
              0);
  } else {
    const std::int64_t raised = alarm.getColumn(0).getInt64(), out_of_sight = onset + 570 * 2'000'000;
    SQLite::Statement early(db, "SELECT count(*) FROM detections WHERE stamp_ns >= ? AND stamp_ns <= ? AND (state != "
                                "'alarm' OR alarm != 'rotor 3 abrupt')");
    early.bind(1, raised);
    early.bind(2, out_of_sight);
    ASSERT_TRUE(early.executeStep());
    EXPECT_EQ(early.getColumn(0).getInt(), 0);
    EXPECT_EQ(db.execAndGet("SELECT count(*) FROM detections WHERE stamp_ns > 9000000000 AND (state != 'alarm' OR "
                            "alarm NOT IN ('rotor 3 abrupt', 'rotor 3 stabilize'))")
                  .getInt(),
              0);
  }

  // The probabilities, and each rotor's condition and effectiveness, as the
  // recorder stored them (no heads: the label's rotor in its condition, an
  // effectiveness only where the condition fixes it, NULL otherwise).
  struct Live {
    std::vector<float> p;
    std::array<std::string, 4> condition;
    std::array<double, 4> effectiveness{};
  };
  std::map<std::int64_t, Live> live;
  SQLite::Statement q(db, "SELECT stamp_ns, probabilities, label, condition_1, condition_2, condition_3, condition_4, "
                          "effectiveness_1, effectiveness_2, effectiveness_3, effectiveness_4 FROM detections WHERE "
                          "state != 'warming_up'");
  std::size_t named_rotor_ok = 0, unnamed_rotors = 0;
  while (q.executeStep()) {
    const auto blob = q.getColumn(1);
    Live l;
    l.p.resize(std::size_t(blob.getBytes()) / sizeof(float));
    std::memcpy(l.p.data(), blob.getBlob(), l.p.size() * sizeof(float));
    for (int r = 0; r < 4; ++r) {
      l.condition[std::size_t(r)] = q.getColumn(3 + r).getString();
      const auto e = q.getColumn(7 + r);
      l.effectiveness[std::size_t(r)] = e.isNull() ? std::numeric_limits<double>::quiet_NaN() : e.getDouble();
    }
    if (!commands) {
      // The label's rotor (if any) carries the label's condition; the others hover at 1.
      const std::string label = q.getColumn(2).getString();
      for (int r = 1; r <= 4; ++r) {
        const std::string prefix = "rotor " + std::to_string(r) + " ";
        const bool named = label.rfind(prefix, 0) == 0;
        std::string said = label.substr(named ? prefix.size() : 0), recorded = l.condition[std::size_t(r - 1)];
        std::replace(said.begin(), said.end(), ' ', '_');
        std::replace(recorded.begin(), recorded.end(), ' ', '_');
        if (named) named_rotor_ok += recorded == said;
        else unnamed_rotors += recorded == "hover" && l.effectiveness[std::size_t(r - 1)] == 1.0;
      }
    }
    live[q.getColumn(0).getInt64()] = l;
  }
  if (!commands) {
    EXPECT_GT(named_rotor_ok, 100u) << "the fault labels' rotors carry their conditions";
    EXPECT_GT(unnamed_rotors, 3u * (7000u - 572u));
  }
  // The recording holds the commands the plant flew: every control step's
  // up to the last (13.996 s). The controller's answer to the final state
  // (14 s) reached the service, which pairs it with the last IMU sample, but
  // no plant step flew it, so the recording does not hold it and the
  // evaluation pairs that sample with the command before: the one window
  // whose inputs differ, left out of the comparison.
  std::int64_t unflown_from = std::numeric_limits<std::int64_t>::max();
  if (commands) {
    EXPECT_EQ(db.execAndGet("SELECT count(*) FROM motor_command").getInt(), 3500);
    EXPECT_EQ(db.execAndGet("SELECT max(stamp_ns) FROM motor_command").getInt64(), 13'996'000'000);
    unflown_from = 14'000'000'000;
  }
  std::ifstream csv(dir.path("offline.csv"));
  std::string line;
  std::getline(csv, line);
  std::size_t compared = 0, unflown = 0, rotor_conditions_differ = 0;
  double worst = 0, worst_effectiveness = 0;
  while (std::getline(csv, line)) {
    std::stringstream ss(line);
    std::string field;
    std::getline(ss, field, ',');  // flight
    std::getline(ss, field, ',');
    const auto it = live.find(std::stoll(field));
    ASSERT_NE(it, live.end()) << "no live detection at " << field;
    if (it->first >= unflown_from) {
      ++unflown;
      continue;
    }
    for (int k = 0; k < 3; ++k) std::getline(ss, field, ',');  // truth, predicted, margin
    ASSERT_EQ(it->second.p.size(), 21u);
    for (std::size_t k = 0; k < 21; ++k) {
      std::getline(ss, field, ',');
      worst = std::max(worst, std::abs(std::stod(field) - double(it->second.p[k])));
    }
    if (commands) {  // a model with per-rotor heads: each rotor's state offline and live
      for (std::size_t r = 0; r < 4; ++r) {
        std::getline(ss, field, ',');
        std::string offline = field.substr(1, field.size() - 2);  // quoted
        std::replace(offline.begin(), offline.end(), ' ', '_');
        std::string recorded = it->second.condition[r];
        std::replace(recorded.begin(), recorded.end(), ' ', '_');
        rotor_conditions_differ += offline != recorded;
      }
      for (std::size_t r = 0; r < 4; ++r) {
        std::getline(ss, field, ',');
        worst_effectiveness = std::max(worst_effectiveness, std::abs(std::stod(field) - it->second.effectiveness[r]));
      }
    }
    ++compared;
  }
  EXPECT_GE(compared, 7000u - 572u);
  EXPECT_EQ(unflown, commands ? 1u : 0u);
  EXPECT_LT(worst, 1e-5);
  if (commands) {
    EXPECT_LT(worst_effectiveness, 1e-5);  // a NaN (NULL) would fail this too
    EXPECT_LE(rotor_conditions_differ, 2u) << "an argmax between two near-equal outputs may flip";
  }
}

INSTANTIATE_TEST_SUITE_P(Inference, LiveInference,
                         ::testing::Values(LiveCase{"ImuSamples", false, "config/models/default.rgm"},
                                           LiveCase{"ImuBatch", true, "config/models/default.rgm"},
                                           LiveCase{"MotorCommands", false, "config/models/family-commands.rgm"},
                                           LiveCase{"ThreeNetworks", false, "config/models/family-commands-3.rgm", true}),
                         [](const ::testing::TestParamInfo<LiveCase>& i) { return i.param.name; });

// Bad samples over DDS, from this process's own participant to a real
// rotorguard-inference: NaN and infinite values, values beyond the IMU's
// range, duplicate and out-of-order stamps are each counted under their
// reason and never produce a detection; a gap restarts the window (warming up
// again); a vehicle beyond --max-vehicles is counted as no slot; the service
// keeps running and every detection it publishes is finite.
TEST(Inference, BadSamplesOverDdsAreCountedAndSkipped) {
  TempDir dir;
  const int domain = 65;
  Fleet fleet(dir, domain);
  Child& inference = fleet.start("rotorguard-inference", {"--model", kModel, "--max-vehicles", "1", "--health-period",
                         "0.2"}, "inference");
  std::mutex m;
  std::vector<rotorguard::Detection> detections;
  rotorguard::InferenceHealth last_health;
  bool any_health = false;
  std::uint64_t sent = 0;
  {
    dds::ParticipantOptions po;
    po.domain_id = domain;
    po.name = "bad-sample-test";
    // The readers outlive the participant, whose DataReaders call them: the
    // service still publishes when this block ends.
    std::unique_ptr<dds::Reader<rotorguard::Detection>> det_reader;
    std::unique_ptr<dds::Reader<rotorguard::InferenceHealth>> health_reader;
    auto owner = std::make_unique<dds::Participant>(po);
    dds::Participant& p = *owner;
    auto imu = p.writer<rotorguard::ImuSample>(dds::stream::kImu, dds::profile::kStreamWriter);
    det_reader = p.reader<rotorguard::Detection>(
        dds::stream::kDetection, dds::profile::kStreamReaderReliable,
        [&](const rotorguard::Detection& d, const dds::fdds::SampleInfo&) {
          std::lock_guard<std::mutex> lock(m);
          detections.push_back(d);
        });
    health_reader = p.reader<rotorguard::InferenceHealth>(
        dds::stream::kInferenceHealth, dds::profile::kLatchedReader,
        [&](const rotorguard::InferenceHealth& h, const dds::fdds::SampleInfo&) {
          std::lock_guard<std::mutex> lock(m);
          last_health = h, any_health = true;
        });
    ASSERT_TRUE(dds::wait_until([&] { return imu.matched() >= 1 && det_reader->matched() >= 1; },
                                std::chrono::seconds(30)))
        << inference.log();

    const std::uint64_t period = 2'000'000;  // 500 Hz
    std::uint64_t seq = 0, last_good = 0;
    std::set<std::uint64_t> good_stamps;
    auto send = [&](std::uint32_t vehicle, std::uint64_t stamp, std::array<double, 3> gyro,
                    std::array<double, 3> force) {
      rotorguard::ImuSample s;
      s.vehicle_id(vehicle);
      s.seq(seq++);
      s.stamp_ns(stamp);
      s.gyro(gyro);
      s.specific_force(force);
      ASSERT_TRUE(imu.write(s));
      ++sent;
    };
    auto good = [&](std::uint64_t stamp) {
      const double w = 0.01 * std::sin(double(stamp) * 1e-8);
      send(7, stamp, {w, -w, 0.5 * w}, {0.1 * w, 0.05, -9.81 + w});
      good_stamps.insert(stamp), last_good = stamp;
    };
    const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
    std::uint64_t i = 0;
    for (; i < 400; ++i) good(i * period);
    // Each bad sample takes one sample's place between two good ones: the good
    // stamps step by two periods, under --gap-factor 2.5.
    for (int round = 0; round < 4; ++round) {
      send(7, i++ * period, {nan, 0, 0}, {0, 0, -9.81});
      good(i++ * period);
      send(7, i++ * period, {0, 0, 0}, {0, inf, -9.81});
      good(i++ * period);
      send(7, i++ * period, {50.0, 0, 0}, {0, 0, -9.81});  // beyond 35 rad/s
      good(i++ * period);
      send(7, last_good, {0, 0, 0}, {0, 0, -9.81});  // the previous good stamp again
      ++i;
      good(i++ * period);
      send(7, last_good - 5 * period, {0, 0, 0}, {0, 0, -9.81});  // before it
      ++i;
      good(i++ * period);
    }
    for (const std::uint64_t end = i + 200; i < end; ++i) good(i * period);
    const std::uint64_t before_gap = last_good;
    i += 500;  // one second without samples
    for (const std::uint64_t end = i + 100; i < end; ++i) good(i * period);
    seq += 3;  // three samples lost on the way
    good(i++ * period);
    for (std::uint64_t k = 0; k < 5; ++k) send(8, k * period, {0, 0, 0}, {0, 0, -9.81});  // no slot left

    ASSERT_TRUE(dds::wait_until(
        [&] {
          std::lock_guard<std::mutex> lock(m);
          return any_health && last_health.samples_in() == sent && detections.size() >= good_stamps.size();
        },
        std::chrono::seconds(30)))
        << inference.log();
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // one more health period: nothing else arrives
    std::lock_guard<std::mutex> lock(m);
    const rotorguard::InferenceHealth& h = last_health;
    EXPECT_EQ(h.samples_in(), sent);
    EXPECT_EQ(h.dropped_non_finite(), 8u);
    EXPECT_EQ(h.dropped_implausible(), 4u);
    EXPECT_EQ(h.dropped_duplicate(), 4u);
    EXPECT_EQ(h.dropped_out_of_order(), 4u);
    EXPECT_EQ(h.dropped_no_slot(), 5u);
    EXPECT_EQ(h.dropped_ring_full(), 0u);
    EXPECT_EQ(h.window_resets(), 1u);
    EXPECT_EQ(h.lost_upstream(), 3u);
    EXPECT_EQ(h.detections(), good_stamps.size());
    EXPECT_EQ(h.vehicles(), 1u);
    // One detection per good sample, none for a bad one or for vehicle 8.
    ASSERT_EQ(detections.size(), good_stamps.size());
    std::set<std::uint64_t> stamps;
    int warming_after_gap = 0, ready_before_gap = 0;
    for (const auto& d : detections) {
      EXPECT_EQ(d.vehicle_id(), 7u);
      stamps.insert(d.stamp_ns());
      for (int k = 0; k < d.classes(); ++k) ASSERT_TRUE(std::isfinite(d.probabilities()[std::size_t(k)]));
      ASSERT_TRUE(std::isfinite(d.margin()));
      if (d.stamp_ns() > before_gap) warming_after_gap += d.state() == rotorguard::DETECTION_WARMING_UP;
      if (d.stamp_ns() <= before_gap) ready_before_gap += d.state() != rotorguard::DETECTION_WARMING_UP;
    }
    EXPECT_EQ(stamps, good_stamps);
    EXPECT_EQ(warming_after_gap, 101) << "the gap restarts the window: 101 samples are under the receptive field";
    EXPECT_GT(ready_before_gap, 0) << "620 samples before the gap fill the 570-sample receptive field";
  }
  inference.signal(SIGINT);
  EXPECT_EQ(inference.wait(std::chrono::seconds(20)).code, 0) << inference.log();
  EXPECT_NE(inference.log().find("non-finite 8, implausible 4, duplicate 4, out of order 4, no slot 5; 1 window "
                                 "restarts, 0 vehicles forgotten; 3 lost upstream"),
            std::string::npos)
      << inference.log();
}

// A model that reads the motor commands, fed IMU samples and no command (an
// IMU-only publisher, or the controller not running): it says at start that
// no writer of the commands came within --wait-timeout and subscribes to the
// IMU anyway; every sample is still classified after --command-wait, counted
// as commands_late in the health topic, and the log says so once per health
// report, naming the topic the commands were expected on; the samples still
// waiting when it stops are classified then.
TEST(Inference, AModelThatReadsTheCommandsSaysWhenNoneCome) {
  TempDir dir;
  const int domain = 67;
  Fleet fleet(dir, domain);
  Child& inference = fleet.start("rotorguard-inference", {"--model", source("config/models/family-commands.rgm"),
                         "--health-period", "0.2", "--wait-timeout", "1", "--command-wait", "8", "--forget-after",
                         "600"}, "inference");
  std::mutex m;
  std::size_t detections = 0;
  rotorguard::InferenceHealth last_health;
  const std::uint64_t sent = 300;
  {
    dds::ParticipantOptions po;
    po.domain_id = domain;
    po.name = "no-command-test";
    // The readers outlive the participant, whose DataReaders call them: the
    // service still publishes when this block ends.
    std::unique_ptr<dds::Reader<rotorguard::Detection>> det_reader;
    std::unique_ptr<dds::Reader<rotorguard::InferenceHealth>> health_reader;
    auto owner = std::make_unique<dds::Participant>(po);
    dds::Participant& p = *owner;
    auto imu = p.writer<rotorguard::ImuSample>(dds::stream::kImu, dds::profile::kStreamWriter);
    det_reader = p.reader<rotorguard::Detection>(dds::stream::kDetection, dds::profile::kStreamReaderReliable,
                                                      [&](const rotorguard::Detection&, const dds::fdds::SampleInfo&) {
                                                        std::lock_guard<std::mutex> lock(m);
                                                        ++detections;
                                                      });
    health_reader = p.reader<rotorguard::InferenceHealth>(
        dds::stream::kInferenceHealth, dds::profile::kLatchedReader,
        [&](const rotorguard::InferenceHealth& h, const dds::fdds::SampleInfo&) {
          std::lock_guard<std::mutex> lock(m);
          last_health = h;
        });
    ASSERT_TRUE(dds::wait_until([&] { return imu.matched() >= 1 && det_reader->matched() >= 1; },
                                std::chrono::seconds(30)))
        << inference.log();
    for (std::uint64_t i = 0; i < sent; ++i) {
      rotorguard::ImuSample s;
      s.vehicle_id(3);
      s.seq(i);
      s.stamp_ns(i * 2'000'000);
      s.gyro({0.0, 0.0, 0.0});
      s.specific_force({0.0, 0.0, -9.81});
      ASSERT_TRUE(imu.write(s));
    }
    // All but the last --command-wait (8) samples, which wait for a command or a later sample.
    ASSERT_TRUE(dds::wait_until(
        [&] {
          std::lock_guard<std::mutex> lock(m);
          return detections >= sent - 8 && last_health.commands_late() >= sent - 8;
        },
        std::chrono::seconds(30)))
        << inference.log();
    std::lock_guard<std::mutex> lock(m);
    EXPECT_EQ(last_health.motor_commands(), 0u);
    EXPECT_EQ(detections, sent - 8);
  }
  inference.signal(SIGINT);
  EXPECT_EQ(inference.wait(std::chrono::seconds(20)).code, 0) << inference.log();
  const std::string log = inference.log();
  EXPECT_NE(log.find("no writer of rotorguard/motor_command within 1 s (--wait-timeout)"), std::string::npos) << log;
  // The last 8 are classified when it stops: every sample taken has its detection.
  EXPECT_NE(log.find("done: 300 samples in, 300 detections published"), std::string::npos) << log;
  EXPECT_NE(log.find("motor commands: 0 taken, 300 samples classified before theirs came"), std::string::npos) << log;
  EXPECT_NE(log.find("; 8 of those samples at the end of their vehicle's stream"), std::string::npos) << log;
  EXPECT_NE(log.find("samples classified without their motor command since the last report (0 commands taken in "
                     "all): the model reads u1..u4 from rotorguard/motor_command (is the controller running?)"),
            std::string::npos)
      << log;
}

// A model that cannot serve the stream is refused at start, with the file and the
// reason (the engine test covers the other reasons: channels, classes, layers).
TEST(Inference, RefusesAModelForAnotherRateOrAMissingOne) {
  TempDir dir;
  Fleet fleet(dir, 64);
  Child& rate = fleet.start("rotorguard-inference", {"--model", kModel, "--imu-rate", "250"}, "rate");
  EXPECT_EQ(rate.wait(std::chrono::seconds(30)).code, 1);
  EXPECT_NE(rate.log().find(kModel + ": trained on IMU samples at 500.000000 Hz; the stream is at 250.000000 Hz"),
            std::string::npos)
      << rate.log();
  Child& missing = fleet.start("rotorguard-inference", {"--model", dir.path("none.rgm")}, "missing");
  EXPECT_EQ(missing.wait(std::chrono::seconds(30)).code, 1);
  EXPECT_NE(missing.log().find(dir.path("none.rgm")), std::string::npos) << missing.log();
}

}  // namespace
}  // namespace rotorguard::testing
