// Shared work: two rotorguard-inference and two rotorguard-recorder processes
// split 32 vehicles (--vehicles, --share; one inference process by a
// content-filtered rotorguard/imu, the other out of the plant's
// rotorguard/imu/batch), in lockstep with a real plant and controller. Every vehicle is classified by
// exactly one inference process and recorded by exactly one recorder; one
// inference process stopped and started again leaves a gap in its own
// vehicles' detections and nowhere else.
#include <gtest/gtest.h>

#include <SQLiteCpp/SQLiteCpp.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "dds/participant.hpp"
#include "dds/types.hpp"
#include "fleet.hpp"
#include "process.hpp"
#include "run_configs.hpp"
#include "shm_clean.hpp"
#include "recording/streams.hpp"

namespace rotorguard::testing {
namespace {

const std::string kModel = source("config/models/default.rgm");
constexpr int kVehicles = 32;
constexpr double kDuration = 16.0;  // [s] of flight
constexpr int kImuPerVehicle = 8000;  // 16 s at 500 Hz
// How long a service may take to exit once asked: a stopping inference process
// waits up to 5 s for its readers' acknowledgements, then deletes its DDS
// entities; with a recorder starved of the CPU that took more than 20 s here.
constexpr std::chrono::seconds kExitWait{60};

struct VehicleRows {
  std::vector<std::int64_t> detection_seqs;  // in seq order
  std::int64_t imu = 0;
};

// Per vehicle: the detections' seqs and the IMU rows of one recording.
std::map<std::uint32_t, VehicleRows> rows_of(const std::string& path) {
  std::map<std::uint32_t, VehicleRows> out;
  SQLite::Database db(path, SQLite::OPEN_READONLY);
  rotorguard::recording::expand_streams(db);
  SQLite::Statement d(db, "SELECT flight, seq FROM detections ORDER BY flight, seq");
  while (d.executeStep()) out[static_cast<std::uint32_t>(d.getColumn(0).getInt64())].detection_seqs.push_back(d.getColumn(1).getInt64());
  SQLite::Statement i(db, "SELECT flight, count(*) FROM imu GROUP BY flight");
  while (i.executeStep()) out[static_cast<std::uint32_t>(i.getColumn(0).getInt64())].imu = i.getColumn(1).getInt64();
  return out;
}

// How many vehicles of a recording (a recorder still writing it: WAL, a commit
// every 0.5 s) already hold their last detection (seq `last`); 0 while it
// cannot be read.
std::size_t vehicles_recorded_to(const std::string& path, std::int64_t last) {
  try {
    SQLite::Database db(path, SQLite::OPEN_READONLY);
    rotorguard::recording::expand_streams(db);
    SQLite::Statement q(db, "SELECT count(*) FROM (SELECT flight FROM detections GROUP BY flight HAVING max(seq) = ?)");
    q.bind(1, last);
    return q.executeStep() ? static_cast<std::size_t>(q.getColumn(0).getInt64()) : 0;
  } catch (const SQLite::Exception&) {
    return 0;  // not yet created, or busy for a moment: asked again
  }
}

// Runs of consecutive seqs: [first, last] each.
std::vector<std::pair<std::int64_t, std::int64_t>> runs(const std::vector<std::int64_t>& seqs) {
  std::vector<std::pair<std::int64_t, std::int64_t>> out;
  for (std::int64_t s : seqs) {
    if (!out.empty() && s == out.back().second + 1) {
      out.back().second = s;
    } else {
      out.emplace_back(s, s);
    }
  }
  return out;
}

TEST(SharedWork, TwoInferenceAndTwoRecordersSplitTheVehiclesAndARestartDisturbsOnlyItsOwn) {
  TempDir dir;
  const int domain = 68;
  const ShmCleanup cleanup(domain);  // also after a failed ASSERT
  const std::string d = std::to_string(domain);
  const std::string plant_cfg = dir.file("plant.yaml", plant_yaml(kDuration, kVehicles, 1, 30));
  const std::string ctl_cfg = dir.file("controller.yaml", controller_yaml());
  // The recorders split otherwise than the inference processes: the union of
  // their files must still hold every vehicle once.
  const std::vector<std::string> recorder_sets = {"1-8,17-24", "9-16,25-32"};
  // Share 0 reads rotorguard/imu through its content filter, share 1 picks
  // its vehicles out of the plant's rotorguard/imu/batch: both ways split alike.
  const auto inference = [&](int share, const std::string& log) {
    std::vector<std::string> argv{bin("rotorguard-inference"), "--model", kModel, "--domain", d, "--vehicles", "1-32",
                                  "--share", std::to_string(share) + "/2", "--instance", std::to_string(share + 1),
                                  // both recorders and this test's own reader
                                  "--wait-detection-readers", "3", "--max-vehicles", "16",
                                  // lockstep: a process that falls behind slows the plant, loses nothing
                                  "--when-full", "wait"};
    if (share == 1) {
      // A step's batch holds 32 of its samples: a ring of 16 is full on every
      // batch, and the DDS thread must wait for room without losing one.
      for (const char* a : {"--imu-batch", "--ring", "16"}) argv.push_back(a);
    }
    return std::make_unique<Child>(argv, dir.path(log));
  };

  // The test's own reader: how far the run has come (the newest detection's
  // stamp of vehicle 1, which inference share 0 handles). Reliable: an
  // inference process that stops waits for its reliable readers'
  // acknowledgements, so once share 0 has exited every detection it wrote has
  // arrived here, and one counted after that is another process's.
  dds::ParticipantOptions po;
  po.domain_id = domain;
  po.name = "shared-work-test";
  std::atomic<std::uint64_t> newest_ns{0}, others_after_stop{0}, own_after_stop{0};
  std::atomic<bool> stopped{false};
  auto p = std::make_unique<dds::Participant>(po);
  auto watch = p->reader<rotorguard::Detection>(
      dds::stream::kDetection, dds::profile::kStreamReaderReliable,
      [&](const rotorguard::Detection& det, const dds::fdds::SampleInfo&) {
        if (det.vehicle_id() == 1) newest_ns.store(det.stamp_ns());
        if (stopped.load()) (det.vehicle_id() <= 16 ? own_after_stop : others_after_stop).fetch_add(1);
      });

  std::string logs;
  std::uint64_t stopped_at = 0;
  {
    Fleet fleet(dir, std::stoi(d));
    Child& r0 = fleet.start("rotorguard-recorder", {"--out", dir.path("r0.sqlite"), "--vehicles", recorder_sets[0]},
                    "r0");
    Child& r1 = fleet.start("rotorguard-recorder", {"--out", dir.path("r1.sqlite"), "--vehicles", recorder_sets[1]},
                    "r1");
    auto i0 = inference(0, "i0.log");
    auto i1 = inference(1, "i1.log");
    Child& controller = fleet.controller(ctl_cfg);
    Child& plant = fleet.plant(plant_cfg, {"--wait-imu-readers", "2", "--wait-recorders", "2"});
    // Stop inference share 0 (vehicles 1-16) 4 s into the flight, start it
    // again once it is gone.
    ASSERT_TRUE(dds::wait_until([&] { return newest_ns.load() >= 4'000'000'000ull; }, std::chrono::seconds(120)))
        << plant.log();
    i0->signal(SIGINT);
    ASSERT_EQ(i0->wait(kExitWait).code, 0) << i0->log();
    stopped.store(true);
    stopped_at = newest_ns.load();
    logs += i0->log();
    // While it is down, the other instance's vehicles go on.
    ASSERT_TRUE(dds::wait_until([&] { return others_after_stop.load() > 2000; }, std::chrono::seconds(60)));
    EXPECT_EQ(own_after_stop.load(), 0u);
    i0 = inference(0, "i0-again.log");
    ASSERT_EQ(plant.wait(std::chrono::seconds(240)).code, 0) << plant.log();
    EXPECT_LT(stopped_at, static_cast<std::uint64_t>(kDuration * 0.5e9)) << "the restart came too late to be seen";
    // The plant is done, but the inference processes may still be working
    // off their last samples and the recorders taking their detections: none
    // of them is stopped before both recordings hold every vehicle's last
    // detection. A stopped inference process does not work off its backlog,
    // and gives its readers at most 5 s to acknowledge what it wrote; a fixed
    // 500 ms here lost the last 306 detections of eight vehicles from one
    // recording on a loaded machine. A detection that never comes is not
    // waited for beyond the timeout: the checks below name it.
    const auto recorded = [&] {
      return vehicles_recorded_to(dir.path("r0.sqlite"), kImuPerVehicle - 1) +
             vehicles_recorded_to(dir.path("r1.sqlite"), kImuPerVehicle - 1);
    };
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    bool complete = false;
    while (!(complete = recorded() == static_cast<std::size_t>(kVehicles)) && std::chrono::steady_clock::now() < give_up) {
      std::this_thread::sleep_for(std::chrono::milliseconds(250));  // a query scans the detections: not too often
    }
    if (!complete) std::printf("not every vehicle's last detection was recorded within 120 s of the plant's end\n");
    for (auto* c : {i0.get(), i1.get()}) {
      c->signal(SIGINT);
      EXPECT_EQ(c->wait(kExitWait).code, 0) << c->log();
    }
    for (auto* c : {&r0, &r1}) {
      c->signal(SIGINT);
      EXPECT_EQ(c->wait(kExitWait).code, 0) << c->log();
    }
    controller.signal(SIGTERM);
    controller.wait(std::chrono::seconds(10));
    logs += i0->log() + i1->log() + r0.log() + r1.log();
    std::smatch m;
    const std::string i1_log = i1->log();
    ASSERT_TRUE(std::regex_search(i1_log, m, std::regex(R"(ring full (\d+),.* (\d+) waits for room)"))) << i1_log;
    EXPECT_EQ(m[1].str(), "0") << i1_log;
    EXPECT_GT(std::stoull(m[2].str()), 0u) << i1_log;
  }
  watch.reset();
  p.reset();

  // Each recorder holds its own vehicles and no other; together, all 32 once,
  // with every IMU sample.
  const auto a = rows_of(dir.path("r0.sqlite")), b = rows_of(dir.path("r1.sqlite"));
  const dds::VehicleSet sa = dds::VehicleSet::parse(recorder_sets[0]), sb = dds::VehicleSet::parse(recorder_sets[1]);
  for (const auto& [id, r] : a) EXPECT_TRUE(sa.contains(id)) << "recorder 0 has vehicle " << id;
  for (const auto& [id, r] : b) EXPECT_TRUE(sb.contains(id)) << "recorder 1 has vehicle " << id;
  ASSERT_EQ(a.size() + b.size(), static_cast<std::size_t>(kVehicles)) << logs;
  {
    SQLite::Database db(dir.path("r0.sqlite"), SQLite::OPEN_READONLY);
    rotorguard::recording::expand_streams(db);
    EXPECT_EQ(db.execAndGet("SELECT value FROM meta WHERE key = 'vehicles'").getString(), "1-8,17-24");
  }
  for (std::uint32_t id = 1; id <= kVehicles; ++id) {
    const VehicleRows& r = sa.contains(id) ? a.at(id) : b.at(id);
    EXPECT_EQ(r.imu, kImuPerVehicle) << "vehicle " << id;
    const auto rs = runs(r.detection_seqs);
    ASSERT_FALSE(rs.empty()) << "no detections of vehicle " << id << "\n" << logs;
    // A detection for every sample the instance saw (warming up at first),
    // to the last.
    EXPECT_EQ(rs.back().second, kImuPerVehicle - 1) << "vehicle " << id;
    if (id > 16) {
      // The instance that ran throughout: one unbroken run.
      EXPECT_EQ(rs.size(), 1u) << "vehicle " << id;
      EXPECT_EQ(rs.front().first, 0) << "vehicle " << id;
    } else {
      // The restarted instance: exactly one gap, around the stop.
      ASSERT_EQ(rs.size(), 2u) << "vehicle " << id;
      const std::int64_t gap_from = rs[0].second + 1, gap_to = rs[1].first;
      EXPECT_NEAR(double(gap_from), double(stopped_at) / 2e6, 500.0) << "vehicle " << id;
      EXPECT_GT(gap_to - gap_from, 50) << "vehicle " << id;  // down for a while, not one lost sample
    }
  }
}

}  // namespace
}  // namespace rotorguard::testing
