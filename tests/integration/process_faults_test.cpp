// Process faults, with real processes over Fast DDS in real time: a stalled
// controller (SIGSTOP for 0.6 s) and a dead one (SIGKILL). The plant flies each vehicle
// on its last motor command for command_hold, then applies its failsafe
// (motors off) and says so (log, rotorguard/vehicle_event FAILSAFE); commands
// that come again end it (COMMANDS_BACK); and the plant itself keeps running
// until its vehicle is down, then ends normally. And rotorguard-monitor
// turning a stalled, killed or restarted inference process and a killed plant
// into QoS events (deadline, liveliness) within their bounds.
#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <mutex>
#include <sstream>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "dds/participant.hpp"
#include "dds/types.hpp"
#include "fleet.hpp"
#include "process.hpp"
#include "run_configs.hpp"
#include "shm_clean.hpp"

namespace rotorguard::testing {
namespace {

constexpr double kHold = 0.3;  // [s] the plant's command_hold

// This test's own participant on `domain`.
std::unique_ptr<dds::Participant> test_participant(int domain) {
  dds::ParticipantOptions po;
  po.domain_id = domain;
  po.name = "process-faults-test";
  return std::make_unique<dds::Participant>(po);
}

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// The environment of processes that are SIGKILLed and started again: UDP
// only (config/dds/one-host-udp.xml says why).
std::vector<std::string> udp_only() {
  return {"FASTRTPS_DEFAULT_PROFILES_FILE=" + source("config/dds/one-host-udp.xml")};
}

TEST(ProcessFaults, AStalledOrDeadControllerMeetsThePlantsFailsafe) {
  TempDir dir;
  const int domain = 77;
  const std::string d = std::to_string(domain);
  const std::string plant_cfg = dir.file(
      "plant.yaml", "clock: realtime\nduration: 12.0\ncommand_hold: " + std::to_string(kHold) +
                        "\nvehicles:\n  - model: " + source("config/vehicles/iris.yaml") + "\n    id: 1\n");
  const std::string ctl_cfg = dir.file("controller.yaml", controller_yaml("{type: hover, altitude_m: 8.0}"));

  std::mutex m;
  std::vector<rotorguard::VehicleEvent> events;
  std::atomic<std::uint64_t> newest_state_ns{0};
  std::atomic<double> altitude{0.0};
  auto p = test_participant(domain);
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

  Fleet fleet(dir, std::stoi(d));
  Child& plant = fleet.plant(plant_cfg);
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
  // The plant's rule, on its own (wall) clock: not before command_hold, and
  // within a few control steps of it.
  double silent_s = -1.0;
  EXPECT_EQ(std::sscanf(failsafe.detail().c_str(), "no motor command for %lf s", &silent_s), 1) << failsafe.detail();
  EXPECT_GE(silent_s, kHold) << failsafe.detail();
  EXPECT_LE(silent_s, kHold + 0.25) << failsafe.detail();
  // In simulated time, from the newest state seen here when the controller
  // stopped: about as long (the newest state runs a little behind the plant,
  // and a loaded plant catching up on the wall clock steps a little faster).
  const double failsafe_after = 1e-9 * double(failsafe.stamp_ns() - stopped_ns);
  EXPECT_GE(failsafe_after, kHold - 0.15);
  EXPECT_LE(failsafe_after, kHold + 0.4);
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

bool running(Child& c);

// In real time, with a command_hold longer than a restart: the controller
// killed (SIGKILL) and started again; the plant holds the last command
// meanwhile, the new controller's commands take over before the hold ends
// (no failsafe), and the vehicle stays up.
TEST(ProcessFaults, AControllerRestartedWithinTheHoldTakesOverWithoutAFailsafe) {
  TempDir dir;
  const int domain = 83;
  const ShmCleanup cleanup(domain);
  const std::string d = std::to_string(domain);
  const std::vector<std::string> udp = udp_only();
  const std::string plant_cfg = dir.file(
      "plant.yaml", "clock: realtime\nduration: 30.0\ncommand_hold: 5.0\nvehicles:\n  - model: " +
                        source("config/vehicles/iris.yaml") + "\n    id: 1\n");
  const std::string ctl_cfg = dir.file("controller.yaml", controller_yaml("{type: hover, altitude_m: 8.0}"));
  std::atomic<double> altitude{0.0}, lowest_after_kill{1e9};
  // Since when (steady ns) the vehicle has hovered at 8 m without climbing or
  // sinking; 0 while it does not.
  std::atomic<std::int64_t> hovering_since{0};
  std::atomic<bool> killed{false}, restarted{false};
  std::atomic<std::int64_t> first_command_ns{0};
  std::atomic<int> failsafes{0}, crashes{0};
  auto p = test_participant(domain);
  auto state_reader = p->reader<rotorguard::VehicleState>(
      dds::stream::kState, dds::profile::kStreamReaderBestEffort,
      [&](const rotorguard::VehicleState& st, const dds::fdds::SampleInfo&) {
        const double a = -st.position()[2];
        altitude.store(a);
        if (killed.load() && a < lowest_after_kill.load()) lowest_after_kill.store(a);
        if (std::abs(a - 8.0) > 0.2 || std::abs(st.velocity()[2]) > 0.1) {
          hovering_since.store(0);
        } else if (hovering_since.load() == 0) {
          hovering_since.store(now_ns());
        }
      });
  auto command_reader = p->reader<rotorguard::MotorCommand>(
      dds::stream::kMotorCommand, dds::profile::kStreamReaderBestEffort,
      [&](const rotorguard::MotorCommand&, const dds::fdds::SampleInfo&) {
        std::int64_t zero = 0;
        if (restarted.load()) first_command_ns.compare_exchange_strong(zero, now_ns());
      });
  auto event_reader = p->reader<rotorguard::VehicleEvent>(
      dds::stream::kVehicleEvent, dds::profile::kLatchedReader,
      [&](const rotorguard::VehicleEvent& e, const dds::fdds::SampleInfo&) {
        if (e.kind() == rotorguard::EVENT_FAILSAFE) failsafes.fetch_add(1);
        if (e.kind() == rotorguard::EVENT_CRASHED) crashes.fetch_add(1);
      });
  Child plant({bin("rotorguard-plant"), "--config", plant_cfg, "--domain", d, "--status-period", "0"},
              dir.path("plant.log"), udp);
  const std::vector<std::string> ctl{bin("rotorguard-controller"), "--config", ctl_cfg, "--domain", d, "--log-level",
                                     "warn"};
  auto controller = std::make_unique<Child>(ctl, dir.path("controller.log"), udp);
  // Settled at 8 m (a second in the band, not a fixed time after the climb:
  // a plant behind the wall clock has flown less of it), so that the command
  // the plant holds is a hover's.
  ASSERT_TRUE(dds::wait_until(
      [&] {
        const std::int64_t since = hovering_since.load();
        return since != 0 && now_ns() - since > 1'000'000'000;
      },
      std::chrono::seconds(60)))
      << "no steady hover at 8 m; now at " << altitude.load() << " m\n" << plant.log();
  controller->signal(SIGKILL);
  controller->wait(std::chrono::seconds(5));
  killed.store(true);
  const auto killed_at = std::chrono::steady_clock::now();
  restarted.store(true);
  const std::int64_t restart_ns = now_ns();
  controller = std::make_unique<Child>(ctl, dir.path("controller-again.log"), udp);
  ASSERT_TRUE(dds::wait_until([&] { return first_command_ns.load() != 0; }, std::chrono::seconds(15)))
      << controller->log();
  const double back_s = 1e-9 * double(first_command_ns.load() - restart_ns);
  std::this_thread::sleep_for(std::chrono::seconds(3));
  std::printf("controller restarted: its first motor command %.2f s after its start (the plant held the last "
              "command %.2f s); lowest altitude meanwhile %.2f m (hover at 8 m), now %.2f m\n",
              back_s, std::chrono::duration<double>(std::chrono::steady_clock::now() - killed_at).count() - 3.0,
              lowest_after_kill.load(), altitude.load());
  EXPECT_LT(back_s, 5.0) << "not within command_hold";
  EXPECT_EQ(failsafes.load(), 0) << plant.log();
  // Open loop on the held command for the restart, it drifts (here 1-3 m),
  // but does not come down; flown again, it stays up.
  EXPECT_GT(lowest_after_kill.load(), 2.0) << "the vehicle fell while the controller was away";
  std::this_thread::sleep_for(std::chrono::seconds(2));
  // The new controller takes the mission over in the air: back to 8 m above
  // the ground, not 8 m above where it found the vehicle.
  EXPECT_NEAR(altitude.load(), 8.0, 1.0) << "the new controller does not hold the mission's altitude";
  EXPECT_EQ(crashes.load(), 0) << plant.log();
  EXPECT_TRUE(running(plant));
  controller->signal(SIGINT);
  controller->wait(std::chrono::seconds(10));
  plant.signal(SIGINT);
  plant.wait(std::chrono::seconds(10));
  p.reset();
  state_reader.reset();
  command_reader.reset();
  event_reader.reset();
}

// Polls `child`'s log until a line holds every one of `parts`; the seconds
// it took from `since`, or a negative value after `timeout`.
// Only the log after `from` (its size when the fault was made) is searched:
// an earlier line of the same kind does not count.
double seconds_until_line(const Child& child, const std::vector<std::string>& parts,
                          std::chrono::steady_clock::time_point since, std::chrono::milliseconds timeout,
                          std::size_t from) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    const std::string text = child.log();
    std::istringstream log(from < text.size() ? text.substr(from) : std::string());
    for (std::string line; std::getline(log, line);) {
      bool all = true;
      for (const std::string& p : parts) all = all && line.find(p) != std::string::npos;
      if (all) return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return -1;
}

bool running(Child& c) { return c.wait(std::chrono::milliseconds(0)).timed_out; }

// In real time: the inference process stalled (SIGSTOP), then killed
// (SIGKILL) and started again, then the plant killed. rotorguard-monitor
// shows each as a QoS event within its bound (deadline 0.5 s, liveliness
// lease 1 s for the streams, 3 s for the health); the restarted inference
// classifies again within one receptive field; the other services keep
// running through it all.
TEST(ProcessFaults, TheMonitorShowsADeadOrStalledPeerAndInferenceComesBackWithinAWindow) {
  TempDir dir;
  const int domain = 79;
  const ShmCleanup cleanup(domain);
  const std::string d = std::to_string(domain);
  const std::vector<std::string> udp = udp_only();
  const std::string model = source("config/models/default.rgm");
  const std::string plant_cfg = dir.file(
      "plant.yaml", "clock: realtime\nduration: 60.0\nvehicles:\n  - model: " + source("config/vehicles/iris.yaml") +
                        "\n    id: 1\n    count: 2\n    spacing: 4.0\n");
  const std::string ctl_cfg = dir.file("controller.yaml", controller_yaml());

  // This test's own view of the detections: the newest seq, and the first
  // classified (not warming up) detection after the restart.
  std::atomic<std::uint64_t> newest_seq{0}, detections{0};
  std::atomic<bool> restarted{false};
  std::atomic<std::int64_t> first_classified_ns{0}, first_after_restart_ns{0};
  std::atomic<std::uint64_t> first_seq_after_restart{0};
  auto p = test_participant(domain);
  auto det_reader = p->reader<rotorguard::Detection>(
      dds::stream::kDetection, dds::profile::kStreamReaderBestEffort,
      [&](const rotorguard::Detection& det, const dds::fdds::SampleInfo&) {
        if (det.vehicle_id() != 1) return;
        detections.fetch_add(1);
        if (restarted.load()) {
          std::int64_t zero = 0;
          if (first_after_restart_ns.compare_exchange_strong(zero, now_ns())) first_seq_after_restart.store(det.seq());
          zero = 0;
          if (det.state() != rotorguard::DETECTION_WARMING_UP) first_classified_ns.compare_exchange_strong(zero, now_ns());
        } else {
          newest_seq.store(det.seq());
        }
      });

  Child monitor({bin("rotorguard-monitor"), "--json", "--domain", d, "--no-imu"}, dir.path("monitor.log"), udp);
  Child controller({bin("rotorguard-controller"), "--config", ctl_cfg, "--domain", d, "--log-level", "warn"},
                   dir.path("controller.log"), udp);
  auto inference = std::make_unique<Child>(
      std::vector<std::string>{bin("rotorguard-inference"), "--model", model, "--domain", d}, dir.path("inference.log"), udp);
  Child plant({bin("rotorguard-plant"), "--config", plant_cfg, "--domain", d, "--status-period", "0",
               "--wait-imu-readers", "1"},
              dir.path("plant.log"), udp);
  ASSERT_TRUE(dds::wait_until([&] { return newest_seq.load() > 1500; }, std::chrono::seconds(30))) << plant.log();
  const auto forever = std::chrono::seconds(10);

  // Stalled: its detections miss their deadline, then its writers their lease.
  auto t = std::chrono::steady_clock::now();
  std::size_t mark = monitor.log().size();
  inference->signal(SIGSTOP);
  const double deadline_s =
      seconds_until_line(monitor, {"\"deadline\"", "rotorguard/detection", "\"vehicle\":1"}, t, forever, mark);
  const double not_alive_s =
      seconds_until_line(monitor, {"\"not_alive\"", "rotorguard/detection", "rotorguard-inference"}, t, forever, mark);
  const double health_s =
      seconds_until_line(monitor, {"\"not_alive\"", "rotorguard/inference_health", "rotorguard-inference"}, t, forever,
                         mark);
  std::printf("stalled inference: deadline event after %.2f s, detections not alive after %.2f s, health not alive "
              "after %.2f s\n", deadline_s, not_alive_s, health_s);
  EXPECT_GE(deadline_s, 0.4);
  EXPECT_LE(deadline_s, 1.0);
  EXPECT_GE(not_alive_s, 0.9);
  EXPECT_LE(not_alive_s, 1.6);
  EXPECT_GE(health_s, 1.8);  // the lease (3 s) less up to one health period (1 s) since the last sample
  EXPECT_LE(health_s, 3.6);
  t = std::chrono::steady_clock::now();
  mark = monitor.log().size();
  inference->signal(SIGCONT);
  const double back_s =
      seconds_until_line(monitor, {"\"alive_again\"", "rotorguard/detection", "rotorguard-inference"}, t, forever,
                         mark);
  EXPECT_GE(back_s, 0.0);
  EXPECT_LE(back_s, 1.0);

  // Killed and started again: the others run on; it classifies again
  // within one receptive field (570 samples, 1.14 s at 500 Hz) of its start.
  const std::uint64_t seq_before_kill = newest_seq.load();
  mark = monitor.log().size();
  inference->signal(SIGKILL);
  inference->wait(std::chrono::seconds(5));
  const auto killed = std::chrono::steady_clock::now();
  EXPECT_GE(seconds_until_line(monitor, {"\"not_alive\"", "rotorguard/detection"}, killed, forever, mark), 0.0);
  EXPECT_TRUE(running(plant) && running(controller) && running(monitor)) << "a service died with inference";
  restarted.store(true);
  const std::int64_t restart_ns = now_ns();
  inference = std::make_unique<Child>(
      std::vector<std::string>{bin("rotorguard-inference"), "--model", model, "--domain", d},
      dir.path("inference-again.log"), udp);
  ASSERT_TRUE(dds::wait_until([&] { return first_classified_ns.load() != 0; }, std::chrono::seconds(20)))
      << inference->log();
  const double first_s = 1e-9 * double(first_after_restart_ns.load() - restart_ns);
  const double classified_s = 1e-9 * double(first_classified_ns.load() - restart_ns);
  const std::uint64_t lost = first_seq_after_restart.load() - seq_before_kill - 1;
  std::printf("inference restarted: first detection %.2f s after its start, first classified %.2f s after (%.2f s "
              "after the first); %llu samples of vehicle 1 without a detection\n",
              first_s, classified_s, classified_s - first_s, static_cast<unsigned long long>(lost));
  EXPECT_LE(classified_s - first_s, 1.14 + 0.5) << "more than one receptive field to classify again";
  EXPECT_LE(classified_s, 8.0);

  // The plant killed: its streams miss their deadline and lease; the
  // controller, inference and monitor run on.
  t = std::chrono::steady_clock::now();
  mark = monitor.log().size();
  plant.signal(SIGKILL);
  plant.wait(std::chrono::seconds(5));
  const double plant_s = seconds_until_line(monitor, {"\"not_alive\"", "rotorguard/ground_truth", "rotorguard-plant"},
                                            t, forever, mark);
  std::printf("plant killed: not alive after %.2f s\n", plant_s);
  EXPECT_GE(plant_s, 0.9);
  EXPECT_LE(plant_s, 1.6);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_TRUE(running(controller) && running(*inference) && running(monitor));
  for (Child* c : {inference.get(), &controller, &monitor}) {
    c->signal(SIGINT);
    EXPECT_EQ(c->wait(std::chrono::seconds(10)).code, 0) << c->log();
  }
  p.reset();
  det_reader.reset();
}

// In real time: the fault injector killed (SIGKILL) and started again with
// its scenario: the plant applies no fault twice; then the plant killed and
// started again: the controller flies the new plant's vehicle, inference
// takes the new stream (gone back to stamp 0) and classifies it again within
// a receptive field, and nobody else stopped.
TEST(ProcessFaults, AKilledInjectorOrPlantStartedAgainIsServedAgainAndNothingIsAppliedTwice) {
  TempDir dir;
  const int domain = 82;
  const ShmCleanup cleanup(domain);
  const std::string d = std::to_string(domain);
  const std::vector<std::string> udp = udp_only();
  const std::string plant_cfg = dir.file(
      "plant.yaml", "clock: realtime\nduration: 40.0\nvehicles:\n  - model: " + source("config/vehicles/iris.yaml") +
                        "\n    id: 1\n");
  const std::string ctl_cfg = dir.file("controller.yaml", controller_yaml());
  const std::string scenario = dir.file(
      "scenario.yaml", "name: once\nevents:\n  - {vehicle: 1, fault: {condition: abrupt, rotor: 2, severity: 0.3, onset: 2.0}}\n");
  std::atomic<std::uint64_t> newest_stamp{0};
  std::atomic<bool> plant_restarted{false};
  std::atomic<std::int64_t> first_new_ns{0}, first_new_classified_ns{0};
  std::atomic<int> took_off{0};
  auto p = test_participant(domain);
  auto det_reader = p->reader<rotorguard::Detection>(
      dds::stream::kDetection, dds::profile::kStreamReaderBestEffort,
      [&](const rotorguard::Detection& det, const dds::fdds::SampleInfo&) {
        newest_stamp.store(det.stamp_ns());
        if (!plant_restarted.load() || det.stamp_ns() > 3'000'000'000ull) return;  // the old plant's
        std::int64_t zero = 0;
        first_new_ns.compare_exchange_strong(zero, now_ns());
        zero = 0;
        if (det.state() != rotorguard::DETECTION_WARMING_UP) first_new_classified_ns.compare_exchange_strong(zero, now_ns());
      });
  auto event_reader = p->reader<rotorguard::VehicleEvent>(
      dds::stream::kVehicleEvent, dds::profile::kLatchedReader,
      [&](const rotorguard::VehicleEvent& e, const dds::fdds::SampleInfo&) {
        if (e.kind() == rotorguard::EVENT_TOOK_OFF) took_off.fetch_add(1);
      });
  const auto scheduled = [](const std::string& log) {
    std::size_t n = 0;
    for (std::size_t at = log.find("scheduled at"); at != std::string::npos; at = log.find("scheduled at", at + 1)) ++n;
    return n;
  };

  Child controller({bin("rotorguard-controller"), "--config", ctl_cfg, "--domain", d, "--log-level", "warn"},
                   dir.path("controller.log"), udp);
  Child inference({bin("rotorguard-inference"), "--model", source("config/models/default.rgm"), "--domain", d},
                  dir.path("inference.log"), udp);
  auto injector = std::make_unique<Child>(
      std::vector<std::string>{bin("rotorguard-fault-injector"), "--scenario", scenario, "--domain", d},
      dir.path("injector.log"), udp);
  auto plant = std::make_unique<Child>(
      std::vector<std::string>{bin("rotorguard-plant"), "--config", plant_cfg, "--domain", d, "--status-period", "0",
                               "--wait-imu-readers", "1", "--wait-injector"},
      dir.path("plant.log"), udp);
  ASSERT_TRUE(dds::wait_until([&] { return newest_stamp.load() > 3'000'000'000ull; }, std::chrono::seconds(30)))
      << plant->log();
  EXPECT_EQ(scheduled(plant->log()), 1u) << plant->log();

  // The injector killed and started again: its scenario comes again, latched;
  // the plant knows the event and applies nothing twice.
  injector->signal(SIGKILL);
  injector->wait(std::chrono::seconds(5));
  injector = std::make_unique<Child>(
      std::vector<std::string>{bin("rotorguard-fault-injector"), "--scenario", scenario, "--domain", d},
      dir.path("injector-again.log"), udp);
  ASSERT_TRUE(dds::wait_until([&] { return injector->log().find("published") != std::string::npos; },
                              std::chrono::seconds(20)))
      << injector->log();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  EXPECT_EQ(scheduled(plant->log()), 1u) << "a fault applied twice\n" << plant->log();
  EXPECT_TRUE(running(*plant) && running(controller) && running(inference));

  // The plant killed and started again.
  plant->signal(SIGKILL);
  plant->wait(std::chrono::seconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_TRUE(running(controller) && running(inference) && running(*injector)) << "a service died with the plant";
  const int took_off_before = took_off.load();
  plant_restarted.store(true);
  const std::int64_t restart_ns = now_ns();
  plant = std::make_unique<Child>(
      std::vector<std::string>{bin("rotorguard-plant"), "--config", plant_cfg, "--domain", d, "--status-period", "0",
                               "--wait-imu-readers", "1", "--wait-injector"},
      dir.path("plant-again.log"), udp);
  ASSERT_TRUE(dds::wait_until([&] { return first_new_classified_ns.load() != 0; }, std::chrono::seconds(30)))
      << plant->log() << inference.log();
  const double first_s = 1e-9 * double(first_new_ns.load() - restart_ns);
  const double classified_s = 1e-9 * double(first_new_classified_ns.load() - restart_ns);
  std::printf("plant restarted: its first detection %.2f s after its start, the first classified %.2f s after (%.2f s "
              "after the first)\n", first_s, classified_s, classified_s - first_s);
  EXPECT_LE(classified_s - first_s, 1.14 + 0.5) << "more than one receptive field to classify the new stream";
  EXPECT_TRUE(dds::wait_until([&] { return took_off.load() > took_off_before; }, std::chrono::seconds(10)))
      << "the controller did not fly the new plant's vehicle";
  // The new run is served its scenario once too.
  EXPECT_TRUE(dds::wait_until([&] { return scheduled(plant->log()) == 1; }, std::chrono::seconds(5))) << plant->log();
  for (Child* c : {plant.get(), injector.get(), &inference, &controller}) {
    c->signal(SIGINT);
    const auto r = c->wait(std::chrono::seconds(20));
    EXPECT_TRUE(r.exited) << c->log();
  }
  p.reset();
  det_reader.reset();
  event_reader.reset();
}

}  // namespace
}  // namespace rotorguard::testing
