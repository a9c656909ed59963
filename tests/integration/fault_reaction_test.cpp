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
#include <gtest/gtest.h>

#include <cstdio>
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

}  // namespace
}  // namespace rotorguard::testing
