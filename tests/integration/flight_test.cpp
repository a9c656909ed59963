// Real processes over Fast DDS in lockstep: rotorguard-plant and
// rotorguard-controller fly, and rotorguard-echo processes record what
// rotorguard/state and rotorguard/imu carried, as any other DDS tool would.
// Doubles are printed with 17 significant digits, so equality is bitwise.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <vector>

#include <nlohmann/json.hpp>

#include <array>
#include <thread>
#include <fstream>
#include "jsonl.hpp"
#include "fleet.hpp"
#include "process.hpp"
#include "run_configs.hpp"

namespace rotorguard::testing {
namespace {

// rotorguard::FlightPhase as echo prints it (idl/VehicleState.idl order).
constexpr int kPhaseFinished = 3;

struct StateRow {
  std::uint64_t stamp_ns;
  std::array<double, 3> position;
  int phase;
};
struct ImuRow {
  std::uint64_t stamp_ns, seq;
  std::array<double, 3> gyro, specific_force;
  bool operator==(const ImuRow& o) const {
    return stamp_ns == o.stamp_ns && seq == o.seq && gyro == o.gyro && specific_force == o.specific_force;
  }
};

// What DDS showed: rotorguard-echo processes subscribed (reliable) before the
// services started, one per topic, as any DDS tool would.
struct Observed {
  std::map<std::uint32_t, std::vector<StateRow>> states;
  std::map<std::uint32_t, std::vector<ImuRow>> imu;
};

Observed read_observed(const std::string& state_file, const std::string& imu_file) {
  Observed o;
  each_line(state_file, [&](const nlohmann::json& j) {
    o.states[j["vehicle_id"]].push_back({j["stamp_ns"], j["position"], j["phase"]});
  });
  each_line(imu_file, [&](const nlohmann::json& j) {
    o.imu[j["vehicle_id"]].push_back({j["stamp_ns"], j["seq"], j["gyro"], j["specific_force"]});
  });
  return o;
}


// Runs controller + plant to completion on `domain`, watched by two echo processes.
struct Run {
  TempDir dir;
  Observed observed;
  std::string plant_log, controller_log;
  ExitStatus plant_exit, controller_exit;
};

std::unique_ptr<Run> fly(int domain, const std::string& plant_cfg, const std::string& controller_cfg) {
  auto run = std::make_unique<Run>();
  const std::string p = run->dir.file("plant.yaml", plant_cfg);
  const std::string c = run->dir.file("controller.yaml", controller_cfg);
  {
    Fleet f(run->dir, domain);
    Child& state_echo = f.echo("state", "state.jsonl");
    Child& imu_echo = f.echo("imu", "imu.jsonl");
    Child& controller = f.controller(c);
    Child& plant = f.plant(p, {"--wait-imu-readers", "1", "--wait-state-readers", "1"});
    run->plant_exit = plant.wait(std::chrono::seconds(240));
    controller.signal(SIGTERM);
    run->controller_exit = controller.wait(std::chrono::seconds(10));
    state_echo.signal(SIGINT);
    imu_echo.signal(SIGINT);
    EXPECT_EQ(state_echo.wait(std::chrono::seconds(10)).code, 0) << state_echo.log();
    EXPECT_EQ(imu_echo.wait(std::chrono::seconds(10)).code, 0) << imu_echo.log();
    run->plant_log = plant.log();
    run->controller_log = controller.log();
  }
  run->observed = read_observed(run->dir.path("state.jsonl"), run->dir.path("imu.jsonl"));
  return run;
}

double horizontal_distance(const StateRow& s, double n, double e) {
  return std::hypot(s.position[0] - n, s.position[1] - e);
}

TEST(Flight, HoverThirtySecondsHoldsPositionWithinFiveCentimetres) {
  auto run = fly(41, plant_yaml(30.0, 1, 7), controller_yaml("{type: hover, altitude_m: 5.0}"));
  ASSERT_TRUE(run->plant_exit.exited && run->plant_exit.code == 0) << run->plant_log;
  EXPECT_TRUE(run->controller_exit.exited && run->controller_exit.code == 0) << run->controller_log;
    const auto& states = run->observed.states[1];
  ASSERT_GE(states.size(), 7000u);  // 30 s at 250 Hz
  // Settled: from 10 s on (take-off and climb to 5 m take under 8 s).
  double worst = 0;
  for (const auto& s : states) {
    if (s.stamp_ns < 10'000'000'000ull) continue;
    const double err = std::sqrt(std::pow(s.position[0], 2) + std::pow(s.position[1], 2) +
                                 std::pow(s.position[2] + 5.0, 2));
    worst = std::max(worst, err);
  }
  EXPECT_LT(worst, 0.05) << "worst 3-D position error after settling: " << worst << " m";
  EXPECT_EQ(states.back().phase, kPhaseFinished);
}

TEST(Flight, SquareOfWaypointsWithinHalfAMetre) {
  // 10 m square at 5 m altitude, 2 m/s cruise.
  const std::string mission =
      "{type: waypoints, cruise_speed: 2.0, waypoints: ["
      "{position: [0, 0, -5]}, {position: [10, 0, -5]}, {position: [10, 10, -5]}, "
      "{position: [0, 10, -5]}, {position: [0, 0, -5]}]}";
  auto run = fly(42, plant_yaml(45.0, 1, 3), controller_yaml(mission));
  ASSERT_TRUE(run->plant_exit.exited && run->plant_exit.code == 0) << run->plant_log;
    const auto& states = run->observed.states[1];
  ASSERT_GE(states.size(), 10000u);
  const double corners[5][2] = {{0, 0}, {10, 0}, {10, 10}, {0, 10}, {0, 0}};
  // Distance from the square's outline, once at altitude (after the first corner).
  auto off_path = [&](const StateRow& s) {
    const double n = s.position[0], e = s.position[1];
    double best = 1e9;
    for (int k = 0; k < 4; ++k) {
      const double an = corners[k][0], ae = corners[k][1], bn = corners[k + 1][0], be = corners[k + 1][1];
      const double dn = bn - an, de = be - ae;
      const double t = std::clamp(((n - an) * dn + (e - ae) * de) / (dn * dn + de * de), 0.0, 1.0);
      best = std::min(best, std::hypot(n - an - t * dn, e - ae - t * de));
    }
    return std::hypot(best, s.position[2] + 5.0);
  };
  double worst = 0;
  bool airborne_at_5 = false;
  int next_corner = 1;
  for (const auto& s : states) {
    if (!airborne_at_5) {
      airborne_at_5 = std::abs(s.position[2] + 5.0) < 0.1 && horizontal_distance(s, 0, 0) < 0.1;
      continue;
    }
    worst = std::max(worst, off_path(s));
    if (next_corner < 5 && horizontal_distance(s, corners[next_corner][0], corners[next_corner][1]) < 0.5) {
      ++next_corner;
    }
  }
  EXPECT_TRUE(airborne_at_5);
  EXPECT_EQ(next_corner, 5) << "corners reached within 0.5 m: " << next_corner - 1 << " of 4";
  EXPECT_LT(worst, 0.5) << "worst distance from the square: " << worst << " m";
}

std::vector<ImuRow> imu_of(Run& run, std::uint32_t id) { return run.observed.imu[id]; }

bool same_stream(const std::vector<ImuRow>& a, const std::vector<ImuRow>& b) { return a == b; }

TEST(Flight, SameSeedGivesBitIdenticalImuStreams) {
  const std::string mission = "{type: random, random: {seed: 5, count: 4}}";
  auto first = fly(43, plant_yaml(8.0, 2, 11), controller_yaml(mission));
  auto second = fly(45, plant_yaml(8.0, 2, 11), controller_yaml(mission));
  auto other = fly(46, plant_yaml(8.0, 2, 12), controller_yaml(mission));
  ASSERT_EQ(first->plant_exit.code, 0) << first->plant_log;
  ASSERT_EQ(second->plant_exit.code, 0) << second->plant_log;
  ASSERT_EQ(other->plant_exit.code, 0) << other->plant_log;
  for (std::uint32_t id : {1u, 2u}) {
    const auto a = imu_of(*first, id), b = imu_of(*second, id), c = imu_of(*other, id);
    ASSERT_EQ(a.size(), 4000u) << "vehicle " << id << ": 8 s at 500 Hz";
    EXPECT_TRUE(same_stream(a, b)) << "vehicle " << id << ": same seed, different IMU stream";
    EXPECT_FALSE(same_stream(a, c)) << "vehicle " << id << ": another seed gave the same stream";
  }
}

TEST(Flight, SixteenVehiclesInOnePlantAllFly) {
  auto run = fly(44, plant_yaml(10.0, 16, 1), controller_yaml("{type: hover, altitude_m: 3.0}"));
  ASSERT_TRUE(run->plant_exit.exited && run->plant_exit.code == 0) << run->plant_log;
    ASSERT_EQ(run->observed.states.size(), 16u);
  for (const auto& [id, states] : run->observed.states) {
    ASSERT_GE(states.size(), 2400u) << "vehicle " << id << "\n" << run->plant_log;
    const auto& last = states.back();
    EXPECT_EQ(last.phase, kPhaseFinished) << "vehicle " << id;
    EXPECT_NEAR(last.position[2], -3.0, 0.05) << "vehicle " << id << " is not at 3 m";
    EXPECT_EQ(run->observed.imu[id].size(), 5000u) << "vehicle " << id;
  }
}

}  // namespace
}  // namespace rotorguard::testing

namespace rotorguard::testing {
namespace {

// The demo's path: rotorguard-launch starts controller, realtime plant and an
// observer; the vehicle takes off in wall-clock time and the launcher stops all.
TEST(Flight, RealtimeRunThroughLaunchTakesOffAndStopsCleanly) {
  TempDir dir;
  const std::string plant = dir.file("plant.yaml", "clock: realtime\nduration: 6.0\nvehicles:\n  - model: " +
                                                       source("config/vehicles/iris.yaml") + "\n");
  const std::string controller = dir.file("controller.yaml", controller_yaml("{type: hover, altitude_m: 5.0}"));
  const std::string states = dir.path("state.jsonl");
  const std::string launch = dir.file(
      "run.yaml", "name: realtime-test\nstop_timeout: 5\nservices:\n"
                  "  - {name: echo, exec: rotorguard-echo, args: [state, --domain, '47', --out, " + states + "]}\n"
                  "  - {name: controller, exec: rotorguard-controller, args: [--config, " + controller +
                  ", --domain, '47']}\n"
                  "  - {name: plant, exec: rotorguard-plant, args: [--config, " + plant +
                  ", --domain, '47', --wait-state-readers, '1'], ends_run: true, delay: 0.5}\n");
  Child run({bin("rotorguard-launch"), launch}, dir.path("launch.log"));
  const ExitStatus st = run.wait(std::chrono::seconds(60));
  ASSERT_FALSE(st.timed_out) << run.log();
  EXPECT_EQ(st.code, 0) << run.log();
  double max_alt = 0;
  std::size_t n = 0;
  each_line(states, [&](const nlohmann::json& j) {
    max_alt = std::max(max_alt, -j["position"][2].get<double>());
    ++n;
  });
  // 6 s of wall time at 250 Hz = 1500 states, the observer matched before the
  // first (--wait-state-readers); best effort on a loaded machine may drop a few.
  EXPECT_GT(n, 1350u);
  // Climbing at 1 m/s after take-off: well above 2 m by the end.
  EXPECT_GT(max_alt, 2.0) << run.log();
}

}  // namespace
}  // namespace rotorguard::testing

namespace rotorguard::testing {
namespace {

// A scripted abrupt fault on rotor 3: the plant's ground truth labels every IMU
// sample, and the label changes on the exact sample of onset.
TEST(Flight, GroundTruthLabelsEveryImuSampleAndChangesOnTheOnsetSample) {
  TempDir dir;
  const std::string p = dir.file(
      "plant.yaml", "duration: 4.0\npeer_timeout: 20\nvehicles:\n  - model: " + source("config/vehicles/iris.yaml") +
                        "\n    faults:\n      - {condition: abrupt, rotor: 3, severity: 0.25, onset: 2.0}\n");
  const std::string c = dir.file("controller.yaml", controller_yaml("{type: hover, altitude_m: 3.0}"));
  const std::string d = "48";
  {
    Fleet fleet(dir, std::stoi(d));
    Child& truth = fleet.start("rotorguard-echo", {"ground_truth", "--reliable", "--out", dir.path("truth.jsonl")},
                       "echo-truth");
    Child& imu = fleet.start("rotorguard-echo", {"imu", "--reliable", "--out", dir.path("imu.jsonl")}, "echo-imu");
    Child& controller = fleet.controller(c);
    // The echo processes read imu and ground_truth; wait for both readers.
    Child& plant = fleet.plant(p, {"--wait-imu-readers", "1", "--wait-truth-readers", "1"});
    ASSERT_EQ(plant.wait(std::chrono::seconds(120)).code, 0) << plant.log();
    controller.signal(SIGTERM);
    controller.wait(std::chrono::seconds(10));
    truth.signal(SIGINT);
    imu.signal(SIGINT);
    truth.wait(std::chrono::seconds(10));
    imu.wait(std::chrono::seconds(10));
  }
  std::vector<std::uint64_t> imu_stamps;
  each_line(dir.path("imu.jsonl"), [&](const nlohmann::json& j) { imu_stamps.push_back(j["stamp_ns"]); });
  std::vector<std::uint64_t> truth_stamps;
  std::uint64_t first_fault = 0;
  bool consistent = true;
  each_line(dir.path("truth.jsonl"), [&](const nlohmann::json& j) {
    const std::uint64_t t = j["stamp_ns"];
    truth_stamps.push_back(t);
    const bool faulty = j["condition"] == 2;  // CONDITION_ABRUPT
    if (faulty && first_fault == 0) first_fault = t;
    consistent = consistent && (faulty == (t >= 2'000'000'000ull)) &&
                 (!faulty || (j["rotor"] == 3 && j["severity"] == 0.25)) && (faulty || j["rotor"] == 0);
  });
  ASSERT_EQ(imu_stamps.size(), 2000u);  // 4 s at 500 Hz
  EXPECT_EQ(truth_stamps, imu_stamps);  // one label per sample, same stamps, same order
  EXPECT_EQ(first_fault, 2'000'000'000ull);
  EXPECT_TRUE(consistent);
}

}  // namespace
}  // namespace rotorguard::testing

namespace rotorguard::testing {
namespace {

// The fault injector publishes a scenario before the plant exists; the plant
// joins late, still gets every event (transient-local), and the scripted fault
// on rotor 3 starts on the exact IMU sample of its onset.
TEST(Flight, LateJoiningPlantGetsTheInjectorsScenario) {
  TempDir dir;
  const std::string scenario = dir.file(
      "scenario.yaml", "name: rotor3\nevents:\n"
                       "  - {vehicle: 1, fault: {condition: stabilize, rotor: 3, severity: 0.3, onset: 1.5, ramp: 2}}\n"
                       "  - {vehicle: 1, fault: {condition: abrupt, rotor: 1, severity: 0.2, onset: 3.0}}\n"
                       "  - {vehicle: 7, fault: {condition: failure, rotor: 2, onset: 1.0}}\n");
  const std::string p = dir.file("plant.yaml", "duration: 4.0\npeer_timeout: 20\nvehicles:\n  - model: " +
                                                   source("config/vehicles/iris.yaml") + "\n");
  const std::string c = dir.file("controller.yaml", controller_yaml("{type: hover, altitude_m: 3.0}"));
  const std::string d = "49";
  {
    Fleet fleet(dir, std::stoi(d));
    Child& injector = fleet.start("rotorguard-fault-injector", {"--scenario", scenario}, "injector");
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the plant joins later
    Child& truth = fleet.start("rotorguard-echo", {"ground_truth", "--reliable", "--out", dir.path("truth.jsonl")},
                       "echo-truth");
    Child& controller = fleet.controller(c);
    Child& plant = fleet.plant(p, {"--wait-truth-readers", "1", "--wait-injector"});
    ASSERT_EQ(plant.wait(std::chrono::seconds(120)).code, 0) << plant.log();
    EXPECT_NE(plant.log().find("stabilize on rotor 3"), std::string::npos) << plant.log();
    EXPECT_EQ(plant.log().find("failure on rotor 2"), std::string::npos) << "vehicle 7 is not this plant's";
    controller.signal(SIGTERM);
    controller.wait(std::chrono::seconds(10));
    truth.signal(SIGINT);
    truth.wait(std::chrono::seconds(10));
    injector.signal(SIGTERM);
    EXPECT_EQ(injector.wait(std::chrono::seconds(10)).code, 0) << injector.log();
  }
  std::size_t n = 0;
  bool consistent = true;
  each_line(dir.path("truth.jsonl"), [&](const nlohmann::json& j) {
    const std::uint64_t t = j["stamp_ns"];
    ++n;
    // Labels: hover before 1.5 s, stabilize on rotor 3 from 1.5 s (the first
    // listed active fault wins while both are on).
    const int want = t < 1'500'000'000ull ? 0 : 1;
    consistent = consistent && j["condition"] == want && j["rotor"] == (want ? 3 : 0);
  });
  EXPECT_EQ(n, 2000u);
  EXPECT_TRUE(consistent);
}

TEST(Flight, InjectorRefusesABadScenarioWithFileLineAndKey) {
  struct Case {
    const char* fault;
    const char* key;
  };
  const Case cases[] = {
      {"{condition: abrupt, rotor: 5, severity: 0.2, onset: 3.0}", "events[0].fault.rotor:"},
      {"{condition: abrupt, rotor: 2, severity: -0.1, onset: 3.0}", "events[0].fault.severity:"},
      {"{condition: melted, rotor: 2, severity: 0.2, onset: 3.0}", "events[0].fault.condition:"},
  };
  for (const Case& c : cases) {
    TempDir dir;
    const std::string scenario =
        dir.file("scenario.yaml", std::string("events:\n  - {vehicle: 1, fault: ") + c.fault + "}\n");
    Fleet fleet(dir, 50);
    Child& injector = fleet.start("rotorguard-fault-injector", {"--scenario", scenario}, "injector");
    const ExitStatus st = injector.wait(std::chrono::seconds(20));
    ASSERT_FALSE(st.timed_out);
    EXPECT_EQ(st.code, 1) << c.fault;
    EXPECT_NE(injector.log().find(scenario + ":2: " + c.key), std::string::npos) << injector.log();
  }
}

}  // namespace
}  // namespace rotorguard::testing

namespace rotorguard::testing {
namespace {

// The paper's controller fault: the injector switches vehicle 1 to Table 2 at
// 2 s, and the controller switches on exactly that step. (The gyro does not show
// the switch in a still hover on the CVODE plant; see the closing note.)
TEST(Flight, InjectedTable2GainSwitchHappensOnTheScheduledStep) {
  TempDir dir;
  const std::string scenario = dir.file("scenario.yaml", "events: []\ngains:\n  - {vehicle: 1, at: 2.0, file: " +
                                                             source("config/gains/paper_table2.yaml") + "}\n");
  const std::string p = dir.file("plant.yaml", "duration: 3.0\npeer_timeout: 20\nvehicles:\n  - model: " +
                                                   source("config/vehicles/iris.yaml") + "\n    position: [0, 0, -3]\n");
  const std::string c = dir.file("controller.yaml", controller_yaml("{type: hover, altitude_m: 0}"));
  const std::string d = "55";
  std::string controller_log;
  {
    Fleet fleet(dir, std::stoi(d));
    fleet.start("rotorguard-fault-injector", {"--scenario", scenario}, "injector");
    Child& imu = fleet.start("rotorguard-echo", {"imu", "--reliable", "--out", dir.path("imu.jsonl")}, "echo-imu");
    Child& controller = fleet.start("rotorguard-controller", {"--config", c}, "controller");
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the switch reaches the controller first
    Child& plant = fleet.plant(p, {"--wait-imu-readers", "1"});
    ASSERT_EQ(plant.wait(std::chrono::seconds(120)).code, 0) << plant.log();
    controller.signal(SIGTERM);
    controller.wait(std::chrono::seconds(10));
    imu.signal(SIGINT);
    imu.wait(std::chrono::seconds(10));
    controller_log = controller.log();
  }
  EXPECT_NE(controller_log.find("t=2.000s switched to gains 'paper_table2'"), std::string::npos) << controller_log;
  std::size_t samples = 0;
  each_line(dir.path("imu.jsonl"), [&](const nlohmann::json&) { ++samples; });
  EXPECT_EQ(samples, 1500u);  // the run went on after the switch
}

}  // namespace
}  // namespace rotorguard::testing
