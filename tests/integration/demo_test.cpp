// The main job as the README runs it: rotorguard-launch config/demo.yaml, every
// service a real process over Fast DDS in real time. Each scripted fault is
// caught by the live detector with its condition and rotor, no alarm names a
// rotor that is not faulted, the nominal vehicle raises none, and the recorder
// keeps a detection for every IMU sample it recorded that the service did not
// drop as implausible. The six are of three sizes (1.5, 2.76 and 0.58 kg).
// The controller reacts to the alarms: the vehicle that loses rotor 2 lands on
// three rotors instead of crashing, and the monitor says when it reacted.
#include <gtest/gtest.h>

#include <SQLiteCpp/SQLiteCpp.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "process.hpp"
#include "recording/streams.hpp"

namespace rotorguard::testing {
namespace {

TEST(Demo, EveryScriptedFaultIsCaughtLiveAndNothingElseAlarms) {
  TempDir dir;
  const std::string run = dir.path("run");
  Child launch({bin("rotorguard-launch"), source("config/demo.yaml")}, dir.path("launch.log"),
               {"ROTORGUARD_DOMAIN_ID=66", "ROTORGUARD_RUN_DIR=" + run});
  const ExitStatus st = launch.wait(std::chrono::seconds(180));
  ASSERT_EQ(st.code, 0) << launch.log();
  const std::string log = launch.log();
  EXPECT_NE(log.find("summary: 6 vehicle(s)"), std::string::npos) << log;

  std::ifstream in(run + "/monitor.json");
  ASSERT_TRUE(in) << "no monitor summary in " << run << "\n" << log;
  const nlohmann::json s = nlohmann::json::parse(in);
  EXPECT_EQ(s["vehicles"], 6);
  EXPECT_EQ(s["false_alarms"], 0) << s.dump(2);
  // An alarm may name another condition first (an abrupt loss of 45% looks like
  // a failure in its first 100 ms), never another rotor.
  EXPECT_EQ(s["misnamed_wrong_rotor"], 0) << s.dump(2);
  EXPECT_EQ(s["faults_missed"], 0) << s.dump(2);
  // config/scenarios/demo.yaml: vehicle -> the fault it gets.
  const std::map<unsigned, std::string> want{{1, "rotor 1 abrupt"},
                                             {2, "rotor 2 destabilize"},
                                             {3, "rotor 3 loss signal"},
                                             {4, "rotor 4 stabilize"},
                                             {5, "rotor 2 failure"}};
  std::map<unsigned, std::string> got;
  for (const auto& f : s["faults"]) {
    got[f["vehicle"].get<unsigned>()] = f["label"].get<std::string>();
    EXPECT_TRUE(f["caught"].get<bool>()) << f.dump();
    // Every hold is at most 2 s; the stabilize fault ramps in over 4 s.
    if (f["caught"].get<bool>()) {
      EXPECT_LT(f["latency_ms"].get<double>(), 6000.0) << f.dump();
    }
  }
  EXPECT_EQ(got, want);
  // The controller acts on the alarms: vehicle 5, its rotor 2 lost at 22 s,
  // flies on three rotors and lands after the detector's failure alarm; the
  // monitor says when. No flight crashes: each ends with the run.
  bool lost_rotor_reaction = false;
  for (const auto& r : s["reactions"]) {
    if (r["vehicle"] == 5 && r["detail"] == "rotor_lost rotor 2") {
      lost_rotor_reaction = true;
      EXPECT_GT(r["stamp_s"].get<double>(), 22.0) << r.dump();
      EXPECT_LT(r["stamp_s"].get<double>(), 22.5) << r.dump();
    }
    EXPECT_NE(r["vehicle"], 6) << "the healthy vehicle reacted: " << r.dump();
  }
  EXPECT_TRUE(lost_rotor_reaction) << s.dump(2);
  EXPECT_GE(s["landed_after_reaction"].get<int>(), 1) << s.dump(2);
  EXPECT_NE(log.find("vehicle 5: REACTION at 22."), std::string::npos) << log;
  EXPECT_NE(log.find("vehicle 5: landed under control at"), std::string::npos) << log;
  EXPECT_EQ(s["ended"]["finished"], 6) << s.dump(2);
  EXPECT_EQ(s["ended"]["crashed"], 0) << s.dump(2);
  EXPECT_EQ(s["ended"]["run_ended"], true) << s.dump(2);
  EXPECT_EQ(s["qos"]["stalled_now"], 0) << s.dump(2);
  EXPECT_NE(log.find("run ended: all 6 vehicle(s) finished or crashed"), std::string::npos) << log;
  EXPECT_EQ(log.find("(stalled)"), std::string::npos) << log;

  SQLite::Database db(run + "/demo.sqlite", SQLite::OPEN_READONLY);
  rotorguard::recording::expand_streams(db);
  const auto count = [&](const std::string& q) { return db.execAndGet(q).getInt64(); };
  const std::int64_t imu = count("SELECT count(*) FROM imu");
  EXPECT_GT(imu, 6 * 30 * 500);  // six vehicles, most of 34 s at 500 Hz (one crashes)
  // A detection for every IMU sample but those the service drops as
  // implausible (a rate beyond 35 rad/s): none, for the simulated gyro
  // saturates at its 2000 deg/s, as a real one does, and the 0.58 kg vehicle
  // spinning on three rotors reaches it.
  const std::string beyond = "(abs(i.gyro_x) > 35 OR abs(i.gyro_y) > 35 OR abs(i.gyro_z) > 35)";
  const std::int64_t implausible = count("SELECT count(*) FROM imu i WHERE " + beyond);
  EXPECT_EQ(implausible, 0);
  // rotorguard-launch stops every service at once: a vehicle's last samples
  // still waiting for their commands when the plant ends are classified as
  // the service stops, and may reach the recorder after it stopped. So a
  // missing detection is allowed only among a flight's last 9 samples (the
  // 8 a sample waits for its command, and one). (In C++: a join of the
  // two unindexed tables takes SQLite minutes.)
  std::set<std::pair<std::int64_t, std::int64_t>> detected;
  {
    SQLite::Statement q(db, "SELECT flight, stamp_ns FROM detections");
    while (q.executeStep()) detected.emplace(q.getColumn(0).getInt64(), q.getColumn(1).getInt64());
  }
  std::map<std::int64_t, std::int64_t> last_stamp;
  std::vector<std::pair<std::int64_t, std::int64_t>> missing;
  {
    SQLite::Statement q(db, "SELECT i.flight, i.stamp_ns, " + beyond + " FROM imu i");
    while (q.executeStep()) {
      const std::int64_t flight = q.getColumn(0).getInt64(), stamp = q.getColumn(1).getInt64();
      last_stamp[flight] = std::max(last_stamp[flight], stamp);
      if (q.getColumn(2).getInt() == 0 && !detected.count({flight, stamp})) missing.emplace_back(flight, stamp);
    }
  }
  for (const auto& [flight, stamp] : missing)
    EXPECT_GT(stamp, last_stamp[flight] - 9 * 2'000'000) << "flight " << flight << " has no detection at " << stamp;
  EXPECT_LE(missing.size(), 6u * 9u);
  EXPECT_EQ(count("SELECT count(*) FROM detections"), imu - implausible - std::int64_t(missing.size()));
  std::ifstream inference_log(run + "/inference.log");
  const std::string service_log((std::istreambuf_iterator<char>(inference_log)), std::istreambuf_iterator<char>());
  EXPECT_NE(service_log.find("non-finite 0, implausible " + std::to_string(implausible) + ", duplicate 0"),
            std::string::npos)
      << service_log;
  EXPECT_EQ(count("SELECT count(*) FROM flights"), 6);
}

}  // namespace
}  // namespace rotorguard::testing
