// Detect, then survive, over DDS in real time with the real services: a
// plant flies three Iris in hover at 6 m; vehicle 1 loses rotor 2 and vehicle
// 2 rotor 1 at 10 s, vehicle 3 flies on healthy. The inference service (the
// shipped model) detects the failures; the controller, with --fault-reaction
// true, reads only its detections (never the ground truth), flies each
// failed vehicle on three rotors and lands it: the plant's touchdown
// judgement says landed, not crashed. With the reaction off the same flights
// crash. The controller's reactions are on rotorguard/vehicle_event, after
// the onset, and none for the healthy vehicle. Real time, not lockstep: the
// plant does not wait for the detector (nothing does), and in lockstep the
// simulation would run ahead of it by as much as the machine is loaded.
//
// Then a campaign, lockstep: rotorguard-campaign --fault-reaction paired
// flies a lost rotor and a strong abrupt loss twice, with the reaction (the
// controllers waiting for each step's detection) and without; twice over,
// the same reactions at the same stamps; rotorguard-eval counts survival.
#include <SQLiteCpp/SQLiteCpp.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "dds/participant.hpp"
#include "dds/types.hpp"
#include "fleet.hpp"
#include "process.hpp"
#include "run_configs.hpp"

namespace rotorguard::testing {
namespace {

struct Seen {
  std::mutex mu;
  std::map<std::uint32_t, std::vector<rotorguard::VehicleEvent>> events;
  bool has(std::uint32_t v, rotorguard::VehicleEventKind k) {
    std::lock_guard<std::mutex> lock(mu);
    for (const auto& e : events[v]) {
      if (e.kind() == k && (k != rotorguard::EVENT_LANDED || e.stamp_ns() > 10'000'000'000ull)) return true;
    }
    return false;
  }
  std::uint64_t first(std::uint32_t v, rotorguard::VehicleEventKind k) {
    std::lock_guard<std::mutex> lock(mu);
    for (const auto& e : events[v]) {
      if (e.kind() == k) return e.stamp_ns();
    }
    return 0;
  }
};

void fly(bool react, int domain, Seen& seen, std::string& logs) {
  TempDir dir;
  const std::string plant_cfg =
      dir.file("plant.yaml", "clock: realtime\nduration: 20.0\nseed: 7\npeer_timeout: 60\nvehicles:\n  - model: " +
                                 source("config/vehicles/iris.yaml") + "\n    id: 1\n    count: 3\n    spacing: 4.0\n");
  const std::string ctl_cfg = dir.file("controller.yaml", controller_yaml("{type: hover, altitude_m: 6.0}"));
  const std::string scenario = dir.file(
      "scenario.yaml",
      "name: lost\nevents:\n  - {vehicle: 1, fault: {condition: failure, rotor: 2, onset: 10.0}}\n"
      "  - {vehicle: 2, fault: {condition: failure, rotor: 1, onset: 10.0}}\n");
  dds::ParticipantOptions po;
  po.domain_id = domain;
  po.name = "fault-reaction-test";
  dds::Participant p(po);
  auto reader = p.reader<rotorguard::VehicleEvent>(
      dds::stream::kVehicleEvent, dds::profile::kLatchedReader,
      [&seen](const rotorguard::VehicleEvent& e, const dds::fdds::SampleInfo&) {
        std::lock_guard<std::mutex> lock(seen.mu);
        seen.events[e.vehicle_id()].push_back(e);
      });
  Fleet fleet(dir, domain);
  fleet.start("rotorguard-fault-injector", {"--scenario", scenario}, "injector");
  Child& inference = fleet.start("rotorguard-inference", {"--model", source("config/models/default.rgm"),
                                                          "--when-full", "wait"});
  Child& controller = fleet.controller(ctl_cfg, {"--fault-reaction", react ? "true" : "false"});
  Child& plant = fleet.plant(plant_cfg, {"--wait-imu-readers", "1", "--wait-injector"});
  const auto r = plant.wait(std::chrono::seconds(120));
  EXPECT_EQ(r.code, 0) << plant.log();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the last events on their way
  logs = plant.log() + controller.log() + inference.log();
}

TEST(FaultReaction, ALostRotorLandsWithTheReactionAndCrashesWithout) {
  Seen on, off;
  std::string on_logs, off_logs;
  fly(true, 95, on, on_logs);
  fly(false, 96, off, off_logs);
  for (std::uint32_t v : {1u, 2u}) {
    EXPECT_TRUE(on.has(v, rotorguard::EVENT_LANDED)) << "vehicle " << v << " with the reaction\n" << on_logs;
    EXPECT_FALSE(on.has(v, rotorguard::EVENT_CRASHED)) << "vehicle " << v << " with the reaction\n" << on_logs;
    EXPECT_TRUE(off.has(v, rotorguard::EVENT_CRASHED)) << "vehicle " << v << " without the reaction\n" << off_logs;
    // The reaction came from the detection: after the onset, within 0.4 s
    // (the default model's failure alarm: its hold and a few windows).
    const std::uint64_t at = on.first(v, rotorguard::EVENT_REACTION);
    EXPECT_GT(at, 10'000'000'000ull) << on_logs;
    EXPECT_LT(at, 10'400'000'000ull) << on_logs;
    EXPECT_EQ(off.first(v, rotorguard::EVENT_REACTION), 0u);  // off: the detections are not read
    std::printf("vehicle %u: reaction %.3f s after the onset, landed at %.3f s\n", v, (double(at) - 10e9) * 1e-9,
                double(on.first(v, rotorguard::EVENT_LANDED)) * 1e-9);
  }
  // The healthy vehicle: no reaction, flown to the end.
  EXPECT_EQ(on.first(3, rotorguard::EVENT_REACTION), 0u) << on_logs;
  EXPECT_FALSE(on.has(3, rotorguard::EVENT_CRASHED));
  EXPECT_TRUE(on.has(3, rotorguard::EVENT_FINISHED));
}

// A campaign's flights as the recording says them: outcome, and the stamps of
// every reaction and landing.
struct Flown {
  std::map<std::uint32_t, std::string> outcome;
  std::map<std::uint32_t, std::vector<std::pair<std::string, long long>>> events;
  std::map<std::uint32_t, double> onset;
};

Flown read_flown(const std::string& path) {
  SQLite::Database db(path, SQLite::OPEN_READONLY);
  Flown f;
  SQLite::Statement q(db, "SELECT flight, outcome FROM flights");
  while (q.executeStep()) f.outcome[std::uint32_t(q.getColumn(0).getInt())] = q.getColumn(1).getString();
  SQLite::Statement e(db, "SELECT flight, kind, stamp_ns FROM events WHERE kind IN ('reaction', 'landed', 'crashed') "
                          "ORDER BY flight, stamp_ns");
  while (e.executeStep()) {
    f.events[std::uint32_t(e.getColumn(0).getInt())].emplace_back(e.getColumn(1).getString(), e.getColumn(2).getInt64());
  }
  SQLite::Statement o(db, "SELECT flight, onset FROM faults");
  while (o.executeStep()) f.onset[std::uint32_t(o.getColumn(0).getInt())] = o.getColumn(1).getDouble();
  return f;
}

TEST(FaultReaction, APairedCampaignSurvivesWithTheReactionCrashesWithoutAndRepeats) {
  TempDir dir;
  const std::string spec = dir.file(
      "lost.yaml", "name: lost\nflights: 2\nduration: 25.0\n"
                   "labels: {hover: 0, stabilize: 0, abrupt: 1, destabilize: 0, loss_signal: 0, failure: 1}\n"
                   "fault: {onset: [8.0, 9.0], severity: {abrupt: [0.7, 0.8]}}\n"
                   "mission: {kinds: {hover: 1, random: 0}, altitude: [6.0, 7.0]}\n");
  std::vector<Flown> runs;
  for (int run = 0; run < 2; ++run) {
    const std::string out = dir.path("paired-" + std::to_string(run) + ".sqlite");
    const int domain = 97 + run;
    // A plant per flight: the two reacting ones one after the other, each
    // with a detector of its own, their twins beside them.
    Child c({bin("rotorguard-campaign"), "--preset", spec, "--seed", "3", "--fault-reaction", "paired", "--out", out,
             "--domain", std::to_string(domain), "--no-progress", "--vehicles-per-plant", "1", "--work-dir",
             dir.path("work-" + std::to_string(run))},
            dir.path("campaign-" + std::to_string(run) + ".log"));
    const ExitStatus st = c.wait(std::chrono::seconds(300));
    ASSERT_EQ(st.code, 0) << c.log();
    runs.push_back(read_flown(out));
    for (const char* detector : {"inference-1.log", "inference-2.log"}) {
      EXPECT_TRUE(std::filesystem::exists(dir.path("work-" + std::to_string(run) + "/" + detector))) << detector;
    }
  }
  const Flown& f = runs[0];
  ASSERT_EQ(f.outcome.size(), 4u) << "two flights and their twins";
  for (std::uint32_t v : {1u, 2u}) {
    // With the reaction: no crash; the reaction after the onset, from the
    // detection within 0.4 s; the lost rotor's vehicle lands.
    EXPECT_NE(f.outcome.at(v), "crashed") << "flight " << v;
    ASSERT_FALSE(f.events.count(v) == 0) << "flight " << v << " had no reaction";
    const auto& [kind, at] = f.events.at(v).front();
    EXPECT_EQ(kind, "reaction");
    EXPECT_GT(double(at) * 1e-9, f.onset.at(v));
    EXPECT_LT(double(at) * 1e-9, f.onset.at(v) + 0.4);
    // Its twin (v + 2): the same fault, no reaction, a crash.
    EXPECT_EQ(f.outcome.at(v + 2), "crashed") << "flight " << v + 2;
    for (const auto& [k, t] : f.events.count(v + 2) ? f.events.at(v + 2) : decltype(f.events.at(v)){}) {
      EXPECT_NE(k, "reaction") << "the twin without the reaction reacted";
    }
  }
  int landed = 0;
  for (std::uint32_t v : {1u, 2u}) {
    for (const auto& [k, t] : f.events.at(v)) landed += k == "landed" && double(t) * 1e-9 > f.onset.at(v);
  }
  EXPECT_GE(landed, 1) << "the lost rotor's vehicle came down under control";
  EXPECT_EQ(runs[0].events, runs[1].events) << "lockstep on the detections: the same reactions at the same stamps";
  EXPECT_EQ(runs[0].outcome, runs[1].outcome);

  // rotorguard-eval: survival with and without, the twins the reaction saved.
  std::string log;
  const ExitStatus ev = run_tool(dir, "rotorguard-eval", {"--model", source("config/models/default.rgm"), "--data",
                                                          dir.path("paired-0.sqlite"), "--report", dir.path("report")},
                                 &log);
  ASSERT_EQ(ev.code, 0) << log;
  EXPECT_NE(log.find("paired twins: 2 saved by the reaction, 0 lost by it"), std::string::npos) << log;
  std::ifstream in(dir.path("report/metrics.json"));
  const nlohmann::json m = nlohmann::json::parse(in);
  const nlohmann::json& s = m.at("survival");
  EXPECT_TRUE(s.at("paired").get<bool>());
  // The failure flight's margin, from the vehicle file the recording keeps.
  std::size_t by_margin = 0;
  for (const auto& [bin, cell] : s.at("with_reaction").at("failure_by_three_rotor_margin").items()) {
    by_margin += cell.at("flights").get<std::size_t>();
  }
  EXPECT_EQ(by_margin, 1u);
  for (const char* c : {"failure", "abrupt"}) {
    EXPECT_EQ(s.at("with_reaction").at("by_condition").at(c).at("survival").get<double>(), 1.0) << c;
    EXPECT_EQ(s.at("without_reaction").at("by_condition").at(c).at("survival").get<double>(), 0.0) << c;
    const double to_reaction = s.at("times").at(c).at("onset_to_reaction").at("median_s").get<double>();
    EXPECT_GT(to_reaction, 0.0);
    EXPECT_LT(to_reaction, 0.4);
  }
}

}  // namespace
}  // namespace rotorguard::testing
