// Process faults, with real processes over Fast DDS in real time: a stalled
// controller (SIGSTOP for 0.6 s) and a dead one (SIGKILL). The plant flies each vehicle
// on its last motor command for command_hold, then applies its failsafe
// (motors off) and says so (log, rotorguard/vehicle_event FAILSAFE); commands
// that come again end it (COMMANDS_BACK); and the plant itself keeps running
// until its vehicle is down, then ends normally.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "dds/participant.hpp"
#include "dds/types.hpp"
#include "process.hpp"
#include "run_configs.hpp"
#include "shm_clean.hpp"

namespace rotorguard::testing {
namespace {

constexpr double kHold = 0.3;  // [s] the plant's command_hold

TEST(ProcessFaults, AStalledOrDeadControllerMeetsThePlantsFailsafe) {
  TempDir dir;
  const int domain = 77;
  const std::string d = std::to_string(domain);
  const std::string plant_cfg = dir.file(
      "plant.yaml", "clock: realtime\nduration: 12.0\ncommand_hold: " + std::to_string(kHold) +
                        "\nvehicles:\n  - model: " + source("config/vehicles/iris.yaml") + "\n    id: 1\n");
  const std::string ctl_cfg = dir.file("controller.yaml", controller_yaml("{type: hover, altitude_m: 8.0}"));

  dds::ParticipantOptions po;
  po.domain_id = domain;
  po.name = "process-faults-test";
  std::mutex m;
  std::vector<rotorguard::VehicleEvent> events;
  std::atomic<std::uint64_t> newest_state_ns{0};
  std::atomic<double> altitude{0.0};
  auto p = std::make_unique<dds::Participant>(po);
  auto event_reader = p->reader<rotorguard::VehicleEvent>(
      dds::stream::kVehicleEvent, dds::profile::kLatchedReader,
      [&](const rotorguard::VehicleEvent& e, const dds::fdds::SampleInfo&) {
        std::lock_guard<std::mutex> lock(m);
        events.push_back(e);
      });
  auto state_reader = p->reader<rotorguard::VehicleState>(
      dds::stream::kState, dds::profile::kStreamReaderBestEffort,
      [&](const rotorguard::VehicleState& s, const dds::fdds::SampleInfo&) {
        newest_state_ns.store(s.stamp_ns());
        altitude.store(-s.position()[2]);
      });
  const auto first = [&](rotorguard::VehicleEventKind kind, std::size_t from = 0) -> const rotorguard::VehicleEvent* {
    std::lock_guard<std::mutex> lock(m);
    for (std::size_t i = from; i < events.size(); ++i)
      if (events[i].kind() == kind) return &events[i];
    return nullptr;
  };
  const auto count = [&] {
    std::lock_guard<std::mutex> lock(m);
    return events.size();
  };

  Child plant({bin("rotorguard-plant"), "--config", plant_cfg, "--domain", d, "--status-period", "0"},
              dir.path("plant.log"));
  auto controller = std::make_unique<Child>(
      std::vector<std::string>{bin("rotorguard-controller"), "--config", ctl_cfg, "--domain", d, "--log-level", "warn"},
      dir.path("controller.log"));
  ASSERT_TRUE(dds::wait_until([&] { return altitude.load() > 3.0; }, std::chrono::seconds(30))) << plant.log();

  // Stalled for 0.6 s: the failsafe after command_hold, commands back after the
  // stall (0.3 s of free fall from about 4 m: the controller catches it).
  controller->signal(SIGSTOP);
  const std::uint64_t stopped_ns = newest_state_ns.load();
  ASSERT_TRUE(dds::wait_until([&] { return first(rotorguard::EVENT_FAILSAFE) != nullptr; }, std::chrono::seconds(5)))
      << plant.log();
  std::this_thread::sleep_for(std::chrono::milliseconds(600 - static_cast<int>(kHold * 1000)));
  controller->signal(SIGCONT);
  ASSERT_TRUE(dds::wait_until([&] { return first(rotorguard::EVENT_COMMANDS_BACK) != nullptr; },
                              std::chrono::seconds(5)))
      << plant.log();
  const rotorguard::VehicleEvent failsafe = *first(rotorguard::EVENT_FAILSAFE);
  const rotorguard::VehicleEvent back = *first(rotorguard::EVENT_COMMANDS_BACK);
  EXPECT_EQ(failsafe.vehicle_id(), 1u);
  EXPECT_NE(failsafe.detail().find("motors off"), std::string::npos) << failsafe.detail();
  // Not before command_hold, and within a few control steps and DDS hops of it
  // (the newest state seen here runs a little behind the plant).
  const double failsafe_after = 1e-9 * double(failsafe.stamp_ns() - stopped_ns);
  EXPECT_GE(failsafe_after, kHold - 0.05);
  EXPECT_LE(failsafe_after, kHold + 0.25);
  EXPECT_GT(back.stamp_ns(), failsafe.stamp_ns());
  EXPECT_NE(plant.log().find("FAILSAFE"), std::string::npos) << plant.log();

  // Dead: the failsafe again, the vehicle comes down, the plant flies on to
  // the end of its duration.
  const std::size_t before_kill = count();
  const std::uint64_t killed_ns = newest_state_ns.load();
  controller->signal(SIGKILL);
  controller->wait(std::chrono::seconds(5));
  ASSERT_TRUE(dds::wait_until([&] { return first(rotorguard::EVENT_FAILSAFE, before_kill) != nullptr; },
                              std::chrono::seconds(5)))
      << plant.log();
  EXPECT_LE(1e-9 * double(first(rotorguard::EVENT_FAILSAFE, before_kill)->stamp_ns() - killed_ns), kHold + 0.25);
  const std::uint64_t at_failsafe = newest_state_ns.load();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_GT(newest_state_ns.load(), at_failsafe) << "the plant stopped publishing";
  // With its motors off the vehicle comes down, and the plant ends its run as
  // it does once no vehicle flies: normally.
  EXPECT_TRUE(dds::wait_until([&] { return first(rotorguard::EVENT_CRASHED, before_kill) != nullptr; },
                              std::chrono::seconds(10)))
      << plant.log();
  const auto done = plant.wait(std::chrono::seconds(30));
  EXPECT_TRUE(done.exited && done.code == 0) << plant.log();
  p.reset();  // its entities first: no callback after this
  state_reader.reset();
  event_reader.reset();
  clean_shm(domain);  // what the SIGKILLed controller left
}

}  // namespace
}  // namespace rotorguard::testing
