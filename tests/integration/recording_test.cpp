// The recorder as a real process: in lockstep it writes exactly what the plant
// published (checked against rotorguard-echo processes that watched the same
// topics, by count and bit for bit), and killed with SIGKILL it leaves a file that
// opens, passes PRAGMA integrity_check and holds every batch it committed;
// started again with --resume it appends to that file and marks the gap.
#include <gtest/gtest.h>

#include <SQLiteCpp/SQLiteCpp.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <thread>
#include <tuple>

#include "dds/participant.hpp"
#include "jsonl.hpp"
#include "fleet.hpp"
#include "process.hpp"
#include "shm_clean.hpp"
#include "recording/streams.hpp"

namespace rotorguard::testing {
namespace {

std::string plant_yaml(double duration, int count) {
  return "clock: lockstep\nduration: " + std::to_string(duration) +
         "\nseed: 3\npeer_timeout: 30\nvehicles:\n  - model: " + source("config/vehicles/iris.yaml") +
         "\n    id: 1\n    count: " + std::to_string(count) +
         "\n    payload: 0.2\n    wind: {speed: 4.0, direction: 1.0, turbulence_w20: 6.0}\n";
}

std::string controller_yaml() {
  return "vehicle: " + source("config/vehicles/iris.yaml") + "\ngains: " + source("config/gains/paper_table1.yaml") +
         "\nmissions:\n  default: {type: random, altitude_m: 4.0, random: {seed: 9, count: 3}}\n";
}

std::int64_t scalar(SQLite::Database& db, const std::string& sql) { return db.execAndGet(sql).getInt64(); }

// Waits up to 60 s until the recorder has committed `n` batches with IMU rows
// to `rec`; returns how many it had.
std::int64_t wait_for_commits(const std::string& rec, std::int64_t n) {
  std::int64_t seen = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (seen < n && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    try {
      SQLite::Database peek(rec, SQLite::OPEN_READONLY);
      rotorguard::recording::expand_streams(peek);
      seen = scalar(peek, "SELECT count(*) FROM commits WHERE imu > 0");
    } catch (const std::exception&) {
      // not created yet
    }
  }
  return seen;
}

using ImuKey = std::pair<std::uint32_t, std::uint64_t>;  // vehicle, seq
using ImuValue = std::tuple<std::uint64_t, std::array<double, 3>, std::array<double, 3>>;

// In both encodings: the rows one keeps every value exactly, the compact one
// each to its column's resolution (recording/streams.hpp).
class RecordingEncodings : public ::testing::TestWithParam<std::string> {};

INSTANTIATE_TEST_SUITE_P(Recording, RecordingEncodings, ::testing::Values("rows", "compact"),
                         [](const auto& info) { return info.param; });

TEST_P(RecordingEncodings, LockstepRecorderWritesExactlyWhatThePlantPublished) {
  const bool exact = GetParam() == "rows";
  // Half a step of the compact encoding's gyro, accelerometer and severity grids.
  const double gyro_step = exact ? 0 : std::ldexp(1.0, -18), accel_step = exact ? 0 : std::ldexp(1.0, -15),
               severity_step = exact ? 0 : std::ldexp(1.0, -21);
  const auto near = [](const std::array<double, 3>& a, const std::array<double, 3>& b, double tol) {
    for (std::size_t k = 0; k < 3; ++k)
      if (!(std::fabs(a[k] - b[k]) <= tol)) return false;
    return true;
  };
  TempDir dir;
  const std::string d = "56";
  const std::string rec = dir.path("run.sqlite");
  const std::string scenario = dir.file(
      "scenario.yaml", "name: recorded\nevents:\n"
                       "  - {vehicle: 2, fault: {condition: abrupt, rotor: 4, severity: 0.3, onset: 2.0}}\n");
  const std::string p = dir.file("plant.yaml", plant_yaml(5.0, 3));
  const std::string c = dir.file("controller.yaml", controller_yaml());
  std::string plant_log, recorder_log;
  {
    Fleet fleet(dir, std::stoi(d));
    Child& injector = fleet.start("rotorguard-fault-injector", {"--scenario", scenario}, "injector");
    Child& imu = fleet.start("rotorguard-echo", {"imu", "--reliable", "--out", dir.path("imu.jsonl")}, "echo-imu");
    Child& truth = fleet.start("rotorguard-echo", {"ground_truth", "--reliable", "--out", dir.path("truth.jsonl")},
                       "echo-truth");
    Child& recorder = fleet.recorder(rec, {"--commit-interval", "0.1", "--encoding", GetParam()});
    Child& controller = fleet.controller(c);
    Child& plant = fleet.plant(p, {"--wait-imu-readers", "1", "--wait-truth-readers", "1", "--wait-recorders", "1",
                       "--wait-injector"});
    const ExitStatus ps = plant.wait(std::chrono::seconds(180));
    plant_log = plant.log();
    ASSERT_EQ(ps.code, 0) << plant_log;
    recorder.signal(SIGINT);
    const ExitStatus rs = recorder.wait(std::chrono::seconds(30));
    recorder_log = recorder.log();
    EXPECT_EQ(rs.code, 0) << recorder_log;
    for (Child* ch : {&controller, &imu, &truth, &injector}) {
      ch->signal(SIGINT);
      EXPECT_EQ(ch->wait(std::chrono::seconds(10)).code, 0) << ch->log();
    }
  }
  // What the echo processes saw on the per-vehicle topics.
  std::map<ImuKey, ImuValue> echoed;
  each_line(dir.path("imu.jsonl"), [&](const nlohmann::json& j) {
    echoed[{j["vehicle_id"], j["seq"]}] = {j["stamp_ns"], j["gyro"], j["specific_force"]};
  });
  std::map<ImuKey, std::tuple<std::uint64_t, int, int, double>> echoed_truth;
  each_line(dir.path("truth.jsonl"), [&](const nlohmann::json& j) {
    echoed_truth[{j["vehicle_id"], j["seq"]}] = {j["stamp_ns"], j["condition"], j["rotor"], j["severity"]};
  });
  ASSERT_EQ(echoed.size(), 3u * 2500u);  // 3 vehicles, 5 s at 500 Hz
  std::smatch m;
  ASSERT_TRUE(std::regex_search(plant_log, m, std::regex(R"((\d+) IMU samples)"))) << plant_log;
  EXPECT_EQ(std::stoul(m[1]), echoed.size());

  SQLite::Database db(rec, SQLite::OPEN_READONLY);
  rotorguard::recording::expand_streams(db);
  EXPECT_EQ(db.execAndGet("PRAGMA integrity_check").getString(), "ok");
  EXPECT_EQ(db.execAndGet("SELECT value FROM meta WHERE key='complete'").getString(), "1");
  ASSERT_EQ(scalar(db, "SELECT count(*) FROM imu"), static_cast<std::int64_t>(echoed.size()));
  SQLite::Statement q(db, "SELECT flight, seq, stamp_ns, gyro_x, gyro_y, gyro_z, accel_x, accel_y, accel_z FROM imu");
  std::size_t same = 0;
  while (q.executeStep()) {
    const ImuKey k{q.getColumn(0).getUInt(), static_cast<std::uint64_t>(q.getColumn(1).getInt64())};
    const ImuValue v{static_cast<std::uint64_t>(q.getColumn(2).getInt64()),
                     {q.getColumn(3).getDouble(), q.getColumn(4).getDouble(), q.getColumn(5).getDouble()},
                     {q.getColumn(6).getDouble(), q.getColumn(7).getDouble(), q.getColumn(8).getDouble()}};
    auto it = echoed.find(k);
    if (it != echoed.end() && std::get<0>(it->second) == std::get<0>(v) &&
        near(std::get<1>(it->second), std::get<1>(v), gyro_step) &&
        near(std::get<2>(it->second), std::get<2>(v), accel_step))
      ++same;
  }
  EXPECT_EQ(same, echoed.size()) << "rows that differ from what rotorguard/imu carried";
  ASSERT_EQ(scalar(db, "SELECT count(*) FROM ground_truth"), static_cast<std::int64_t>(echoed_truth.size()));
  SQLite::Statement t(db, "SELECT flight, seq, stamp_ns, condition, rotor, severity FROM ground_truth");
  const std::map<std::string, int> code = {{"hover", 0}, {"abrupt", 2}};
  std::size_t same_truth = 0;
  while (t.executeStep()) {
    const ImuKey k{t.getColumn(0).getUInt(), static_cast<std::uint64_t>(t.getColumn(1).getInt64())};
    const auto cond = code.find(t.getColumn(3).getString());
    const std::tuple<std::uint64_t, int, int, double> v{static_cast<std::uint64_t>(t.getColumn(2).getInt64()),
                                                        cond == code.end() ? -1 : cond->second, t.getColumn(4).getInt(),
                                                        t.getColumn(5).getDouble()};
    auto it = echoed_truth.find(k);
    if (it != echoed_truth.end() && std::get<0>(it->second) == std::get<0>(v) &&
        std::get<1>(it->second) == std::get<1>(v) && std::get<2>(it->second) == std::get<2>(v) &&
        std::fabs(std::get<3>(it->second) - std::get<3>(v)) <= severity_step)
      ++same_truth;
  }
  EXPECT_EQ(same_truth, echoed_truth.size());
  // Every rotor's own truth, as the plant published it: vehicle 2's rotor 4
  // abrupt at 30% from 2 s (0.7 of its thrust left), every other rotor nominal.
  std::map<ImuKey, std::pair<std::vector<int>, std::vector<double>>> echoed_rotors;
  each_line(dir.path("truth.jsonl"), [&](const nlohmann::json& j) {
    echoed_rotors[{j["vehicle_id"], j["seq"]}] = {j["rotor_conditions"].get<std::vector<int>>(),
                                                 j["rotor_effectiveness"].get<std::vector<double>>()};
  });
  std::size_t abrupt_rows = 0, rotor_rows = 0;
  rotorguard::recording::scan_truth(db, [&](std::uint32_t flight, const std::vector<rotorguard::recording::TruthRow>& rows) {
    for (const auto& r : rows) {
      const bool after = flight == 2 && r.stamp_ns >= 2'000'000'000u;
      ASSERT_EQ(r.conditions, (std::array<int, 4>{0, 0, 0, after ? 2 : 0})) << flight << " " << r.seq;
      EXPECT_NEAR(r.effectiveness[3], after ? 0.7 : 1.0, 1e-6);
      abrupt_rows += after;
      const auto& e = echoed_rotors.at({flight, r.seq});
      bool same = e.first == std::vector<int>(r.conditions.begin(), r.conditions.end());
      for (std::size_t k = 0; k < 4; ++k) same = same && std::fabs(e.second[k] - r.effectiveness[k]) <= severity_step;
      rotor_rows += same;
    }
  });
  EXPECT_EQ(abrupt_rows, 1501u);  // 2 s to 5 s at 500 Hz, both ends
  EXPECT_EQ(rotor_rows, echoed_rotors.size());
  // Every control step's state and command of every vehicle: 1250 steps and the
  // states at t = 0; the plant's final batch marks the last ones finished.
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM state"), 3 * (1250 + 1));
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM state WHERE phase = 'finished'"), 3);
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM state WHERE phase = 'finished' AND stamp_ns = 5000000000"), 3);
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM motor_command"), 3 * 1250);
  EXPECT_EQ(scalar(db, "SELECT count(DISTINCT stamp_ns) FROM motor_command"), 1250);
  // The flights table: what the plant, injector and events said.
  EXPECT_EQ(db.execAndGet("SELECT label FROM flights WHERE flight=2").getString(), "rotor 4 abrupt");
  EXPECT_EQ(db.execAndGet("SELECT label FROM flights WHERE flight=1").getString(), "hover");
  EXPECT_EQ(db.execAndGet("SELECT scenario FROM flights WHERE flight=3").getString(), "recorded");
  EXPECT_DOUBLE_EQ(db.execAndGet("SELECT payload FROM flights WHERE flight=3").getDouble(), 0.2);
  EXPECT_DOUBLE_EQ(db.execAndGet("SELECT wind_speed FROM flights WHERE flight=1").getDouble(), 4.0);
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM flights WHERE outcome='finished'"), 3);
  // Wind acts: turbulence makes the recorded air velocity vary.
  EXPECT_GT(db.execAndGet("SELECT max(wind_n) - min(wind_n) FROM state WHERE flight=1").getDouble(), 0.1);
  EXPECT_NE(recorder_log.find("(0 steps missing, 0 plant(s) without their final step)"), std::string::npos)
      << recorder_log;
}

TEST(Recording, SigkilledRecorderLeavesAValidFileWithEveryCommittedBatch) {
  TempDir dir;
  const std::string d = "57";
  const std::string rec = dir.path("killed.sqlite");
  const std::string p = dir.file("plant.yaml", plant_yaml(60.0, 8));
  const std::string c = dir.file("controller.yaml", controller_yaml());
  std::int64_t seen_commits = 0;
  {
    Fleet fleet(dir, std::stoi(d));
    Child& recorder = fleet.recorder(rec, {"--commit-interval", "0.05"});
    Child& controller = fleet.controller(c);
    Child& plant = fleet.plant(p, {"--wait-recorders", "1"});
    // Kill it mid-run, once it has committed a few batches with data.
    seen_commits = wait_for_commits(rec, 5);
    ASSERT_GE(seen_commits, 5) << recorder.log();
    recorder.signal(SIGKILL);
    const ExitStatus rs = recorder.wait(std::chrono::seconds(10));
    EXPECT_EQ(rs.signal, SIGKILL);
    plant.signal(SIGTERM);
    controller.signal(SIGTERM);
    plant.wait(std::chrono::seconds(60));
    controller.wait(std::chrono::seconds(20));
  }
  clean_shm(57);
  SQLite::Database db(rec, SQLite::OPEN_READONLY);
  rotorguard::recording::expand_streams(db);
  EXPECT_EQ(db.execAndGet("PRAGMA integrity_check").getString(), "ok");
  EXPECT_EQ(db.execAndGet("SELECT value FROM meta WHERE key='complete'").getString(), "0");
  const std::int64_t commits = scalar(db, "SELECT count(*) FROM commits WHERE imu > 0");
  EXPECT_GE(commits, seen_commits);  // every commit seen before the kill is still there
  // Exactly the committed rows: each commit row counts what its transaction wrote.
  for (const char* table : {"imu", "ground_truth", "state", "motor_command"}) {
    EXPECT_EQ(scalar(db, std::string("SELECT count(*) FROM ") + table),
              scalar(db, std::string("SELECT coalesce(sum(") + table + "), 0) FROM commits"))
        << table;
  }
  // Whole steps, in order: every vehicle's IMU samples are 0..n-1 with no hole,
  // and all vehicles stop at the same step.
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM (SELECT flight FROM imu GROUP BY flight HAVING max(seq) + 1 != count(*))"),
            0);
  EXPECT_EQ(scalar(db, "SELECT count(DISTINCT n) FROM (SELECT count(*) AS n FROM imu GROUP BY flight)"), 1);
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM flights"), 8);
}

// In lockstep, the controller SIGKILLed mid-run: the plant waits its
// peer_timeout for the missing commands, then ends the run by the path a
// signal takes (final states, each flight's end, the recorder's last step)
// and only then fails, saying which vehicles it waited for. The recording is
// whole: every flight ended, every step up to the last, no gap.
TEST(Recording, ALockstepControllerThatDiesEndsTheRunCleanlyAndThePlantSaysWhy) {
  TempDir dir;
  const std::string d = "86";
  const std::string rec = dir.path("peer.sqlite");
  const std::string p = dir.file("plant.yaml", "clock: lockstep\nduration: 600\nseed: 3\npeer_timeout: 1.5\nvehicles:\n"
                                               "  - model: " + source("config/vehicles/iris.yaml") +
                                               "\n    id: 1\n    count: 2\n");
  const std::string c = dir.file("controller.yaml", controller_yaml());
  ExitStatus plant_status, recorder_status;
  std::string plant_log;
  {
    Fleet fleet(dir, std::stoi(d));
    Child& recorder = fleet.recorder(rec, {"--commit-interval", "0.1"});
    Child& controller = fleet.controller(c);
    Child& plant = fleet.plant(p, {"--wait-recorders", "1"});
    ASSERT_GE(wait_for_commits(rec, 3), 3) << recorder.log();
    controller.signal(SIGKILL);
    controller.wait(std::chrono::seconds(10));
    plant_status = plant.wait(std::chrono::seconds(60));
    plant_log = plant.log();
    recorder.signal(SIGINT);
    recorder_status = recorder.wait(std::chrono::seconds(30));
  }
  clean_shm(86);
  ASSERT_FALSE(plant_status.timed_out) << plant_log;
  EXPECT_EQ(plant_status.code, 1) << plant_log;
  EXPECT_NE(plant_log.find("lockstep: no motor command for t="), std::string::npos) << plant_log;
  EXPECT_NE(plant_log.find("from vehicle(s) 1, 2 within 1.5 s"), std::string::npos) << plant_log;
  EXPECT_EQ(recorder_status.code, 0) << "the recorder got the plant's last step";
  SQLite::Database db(rec, SQLite::OPEN_READONLY);
  rotorguard::recording::expand_streams(db);
  EXPECT_EQ(db.execAndGet("SELECT value FROM meta WHERE key='complete'").getString(), "1");
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM flights WHERE outcome='finished' AND end_time > 0 AND end_time < 600"), 2);
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM (SELECT flight FROM imu GROUP BY flight HAVING max(seq) + 1 != count(*))"),
            0);
  EXPECT_GT(scalar(db, "SELECT count(*) FROM imu"), 0);
}

// In real time, the recorder SIGKILLed and started again with --resume on
// the same file: every committed row stays, each flight has a gaps row for
// the restart, every other hole in its IMU seqs (steps a real-time stream
// lost) has one too, and the latched vehicle events that came again are not
// written twice.
TEST(Recording, ARestartedRecorderResumesTheFileAndMarksTheGap) {
  TempDir dir;
  const int domain = 80;
  const ShmCleanup cleanup(domain);
  const std::string d = std::to_string(domain);
  // A SIGKILLed process started again: UDP only (config/dds/one-host-udp.xml says why).
  const std::vector<std::string> udp = {"FASTRTPS_DEFAULT_PROFILES_FILE=" + source("config/dds/one-host-udp.xml")};
  const std::string rec = dir.path("run.sqlite");
  const std::string p = dir.file(
      "plant.yaml", "clock: realtime\nduration: 20.0\nvehicles:\n  - model: " + source("config/vehicles/iris.yaml") +
                        "\n    id: 1\n    count: 2\n    spacing: 4.0\n");
  const std::string c = dir.file("controller.yaml", controller_yaml());
  const auto committed_imu = [&] {
    try {
      SQLite::Database peek(rec, SQLite::OPEN_READONLY);
      rotorguard::recording::expand_streams(peek);
      return scalar(peek, "SELECT count(*) FROM imu");
    } catch (const std::exception&) {
      return std::int64_t{0};
    }
  };
  const std::vector<std::string> recorder_argv{bin("rotorguard-recorder"), "--out", rec, "--domain", d, "--resume",
                                               "--commit-interval", "0.2"};
  double down_s = 0, first_row_s = 0;
  std::string logs;
  {
    auto recorder = std::make_unique<Child>(recorder_argv, dir.path("recorder.log"), udp);
    Fleet fleet(dir, domain, udp);
    Child& controller = fleet.controller(c);
    Child& plant = fleet.plant(p, {"--wait-recorders", "1"});
    ASSERT_TRUE(dds::wait_until([&] { return committed_imu() > 2000; }, std::chrono::seconds(30))) << recorder->log();
    recorder->signal(SIGKILL);
    EXPECT_EQ(recorder->wait(std::chrono::seconds(10)).signal, SIGKILL);
    const std::int64_t before = committed_imu();
    const auto killed = std::chrono::steady_clock::now();
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));
    EXPECT_TRUE(plant.wait(std::chrono::milliseconds(0)).timed_out) << "the plant stopped with its recorder";
    recorder = std::make_unique<Child>(recorder_argv, dir.path("recorder-again.log"), udp);
    ASSERT_TRUE(dds::wait_until([&] { return committed_imu() > before; }, std::chrono::seconds(20))) << recorder->log();
    first_row_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
    const auto pr = plant.wait(std::chrono::seconds(60));
    EXPECT_TRUE(pr.exited && pr.code == 0) << plant.log();
    recorder->signal(SIGINT);
    const auto rr = recorder->wait(std::chrono::seconds(20));
    // Done, but a resumed recording with gaps says so: exit 3.
    EXPECT_TRUE(rr.exited && rr.code == 3) << recorder->log();
    controller.signal(SIGTERM);
    controller.wait(std::chrono::seconds(10));
    logs = recorder->log();
  }
  SQLite::Database db(rec, SQLite::OPEN_READONLY);
  rotorguard::recording::expand_streams(db);
  EXPECT_EQ(db.execAndGet("PRAGMA integrity_check").getString(), "ok");
  EXPECT_EQ(db.execAndGet("SELECT value FROM meta WHERE key='complete'").getString(), "1");
  EXPECT_EQ(db.execAndGet("SELECT value FROM meta WHERE key='resumed'").getString(), "1");
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM flights"), 2);
  // Every hole in a flight's seqs is a gaps row: one for the restart, and
  // any steps the real-time stream lost on the way ('not received').
  ASSERT_EQ(scalar(db, "SELECT count(*) FROM gaps WHERE reason = 'recorder restart'"), 2) << logs;
  SQLite::Statement g(db, "SELECT flight, from_seq, to_seq, after_stamp_ns, before_stamp_ns FROM gaps "
                          "WHERE reason = 'recorder restart' ORDER BY flight");
  while (g.executeStep()) {
    const std::int64_t flight = g.getColumn(0).getInt64(), from = g.getColumn(1).getInt64(),
                       to = g.getColumn(2).getInt64();
    const std::string f = std::to_string(flight);
    EXPECT_GT(to, from) << "flight " << f;
    EXPECT_EQ(scalar(db, "SELECT count(*) FROM imu WHERE flight=" + f + " AND seq BETWEEN " + std::to_string(from) +
                             " AND " + std::to_string(to)),
              0);
    EXPECT_EQ(scalar(db, "SELECT max(seq) + 1 - count(*) FROM imu WHERE flight=" + f),
              scalar(db, "SELECT coalesce(sum(to_seq - from_seq + 1), 0) FROM gaps WHERE flight=" + f))
        << "a hole not marked, flight " << f;
    EXPECT_EQ(scalar(db, "SELECT count(DISTINCT seq) FROM imu WHERE flight=" + f),
              scalar(db, "SELECT count(*) FROM imu WHERE flight=" + f));
    const double gap_s = 1e-9 * double(g.getColumn(4).getInt64() - g.getColumn(3).getInt64());
    down_s = std::max(down_s, gap_s);
    std::printf("flight %s: restart gap of seqs %lld-%lld (%lld samples, %.2f s of flight); %lld more samples in "
                "%lld gap(s) not received\n",
                f.c_str(), static_cast<long long>(from), static_cast<long long>(to),
                static_cast<long long>(to - from + 1), gap_s,
                static_cast<long long>(scalar(db, "SELECT coalesce(sum(to_seq - from_seq + 1), 0) FROM gaps WHERE "
                                                  "reason = 'not received' AND flight=" + f)),
                static_cast<long long>(scalar(db, "SELECT count(*) FROM gaps WHERE reason = 'not received' AND "
                                                  "flight=" + f)));
  }
  std::printf("recorder killed -> first new row committed: %.2f s (1 s of it down on purpose)\n", first_row_s);
  EXPECT_GE(down_s, 1.0);  // at least the second it was down
  // At most the time from the kill to the first new committed row (and a
  // commit interval of the old recorder's before the kill).
  EXPECT_LE(down_s, first_row_s + 0.5);
  // The latched events came again to the new recorder: each once.
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM (SELECT 1 FROM events GROUP BY flight, stamp_ns, kind HAVING count(*) > 1)"),
            0);
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM events WHERE kind='took_off'"), 2);
}

// Where /dev/shm has no room for shared-memory segments (a container's is
// 64 MB, and a touched page of a full tmpfs is a SIGBUS), every service talks
// UDP alone and says so: each of these three runs in a mount namespace of its
// own whose /dev/shm is a 4 MB tmpfs, and the recording still holds every
// sample the plant published.
TEST(Recording, ServicesWithoutRoomInDevShmTalkUdpAndLoseNothing) {
  if (std::system("unshare -m true >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "unshare -m is not permitted here (needs root or CAP_SYS_ADMIN)";
  }
  TempDir dir;
  const std::string d = "58";
  const auto small_shm = [](std::vector<std::string> argv) {
    std::vector<std::string> out = {"/usr/bin/unshare", "-m", "/bin/sh", "-c",
                                    "mount -t tmpfs -o size=4m tmpfs /dev/shm && exec \"$@\"", "sh"};
    out.insert(out.end(), argv.begin(), argv.end());
    return out;
  };
  const std::string rec = dir.path("run.sqlite");
  const std::string p = dir.file("plant.yaml", plant_yaml(3.0, 2));
  const std::string c = dir.file("controller.yaml", controller_yaml());
  std::string logs;
  {
    Fleet fleet(dir, std::stoi(d));
    fleet.via(small_shm);
    Child& recorder = fleet.recorder(rec);
    Child& controller = fleet.start("rotorguard-controller", {"--config", c});
    Child& plant = fleet.plant(p, {"--wait-recorders", "1"});
    ASSERT_EQ(plant.wait(std::chrono::seconds(120)).code, 0) << plant.log();
    for (Child* ch : {&recorder, &controller}) {
      ch->signal(SIGINT);
      EXPECT_EQ(ch->wait(std::chrono::seconds(30)).code, 0) << ch->log();
    }
    for (Child* ch : {&plant, &recorder, &controller}) {
      const std::string log = ch->log();
      EXPECT_NE(log.find("/dev/shm has 4.0 MB free: DDS over UDP only"), std::string::npos) << log;
      logs += log;
    }
  }
  SQLite::Database db(rec, SQLite::OPEN_READONLY);
  rotorguard::recording::expand_streams(db);
  EXPECT_EQ(scalar(db, "SELECT count(*) FROM imu"), 2 * 1500) << logs;  // 3 s at 500 Hz, two vehicles
  EXPECT_EQ(scalar(db, "SELECT count(DISTINCT flight) FROM imu"), 2);
}

}  // namespace
}  // namespace rotorguard::testing
