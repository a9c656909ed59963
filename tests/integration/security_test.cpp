// DDS Security (deploy/security/make_pki.sh, --security DIR), with real
// processes in real time: a plant, controller and fault injector with their
// certificates fly two vehicles; the legitimate injector fails a rotor of
// vehicle 2. Three intruders try to read the IMU and to fail a rotor of
// vehicle 1: a participant without security, one whose certificate and
// permissions come from another CA, and one with a valid certificate but
// without the permission (the controller's identity). None of them reads one
// IMU sample, vehicle 1 never has a fault, and a fault injector started with
// the controller's identity refuses to start. A participant with the monitor's
// identity reads the IMU, and sees vehicle 2's fault: the secure path works.
// The controller reacts to detections (--fault-reaction true): the intruders
// also forge rotorguard/detection alarms (rotor 1 lost) for both vehicles
// all flight long, and the controller never reacts to one for vehicle 1;
// the same alarm for vehicle 2 from the inference's identity is acted on.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "dds/participant.hpp"
#include "dds/types.hpp"
#include "fleet.hpp"
#include "process.hpp"
#include "run_configs.hpp"
#include "shm_clean.hpp"

namespace rotorguard::testing {
namespace {

std::string make_pki(const TempDir& dir, const std::string& name) {
  const std::string out = dir.path(name);
  const std::string cmd = source("deploy/security/make_pki.sh") + " " + out + " > " + dir.path(name + ".log") + " 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  return out;
}

struct ImuCount {
  std::atomic<std::uint64_t> n{0};
  std::unique_ptr<dds::Reader<rotorguard::ImuSample>> reader;
};

TEST(Security, WithoutACertificateOrThePermissionNoneReadsTheImuOrFailsARotor) {
  TempDir dir;
  const int domain = 78;
  const ShmCleanup cleanup(domain);
  const std::string d = std::to_string(domain);
  const std::string pki = make_pki(dir, "pki");
  const std::string foreign = make_pki(dir, "foreign-pki");  // another CA: valid-looking, not ours
  ASSERT_FALSE(HasFailure());

  // peer_timeout: the plant waits for the monitor's IMU reader; secure
  // discovery among eight participants, the intruders' handshakes failing
  // beside it, once took more than the default 10 s on a loaded machine.
  const std::string plant_cfg = dir.file(
      "plant.yaml", "clock: realtime\nduration: 6.0\npeer_timeout: 60\nvehicles:\n  - model: " + source("config/vehicles/iris.yaml") +
                        "\n    id: 1\n    count: 2\n    spacing: 4.0\n");
  const std::string ctl_cfg = dir.file("controller.yaml", controller_yaml());
  const std::string scenario = dir.file(
      "scenario.yaml", "name: legit\nevents:\n  - {vehicle: 2, fault: {condition: failure, rotor: 3, onset: 2.0}}\n");

  const auto options = [&](const std::string& name, const std::string& security, const std::string& identity) {
    dds::ParticipantOptions po;
    po.domain_id = domain;
    po.name = name;
    po.security_dir = security;
    po.identity = identity;
    return po;
  };
  // What the monitor's identity sees: the IMU, and every vehicle's worst
  // ground-truth condition.
  auto monitor = std::make_unique<dds::Participant>(options("security-test-monitor", pki, "monitor"));
  ImuCount monitor_imu;
  monitor_imu.reader = monitor->reader<rotorguard::ImuSample>(
      dds::stream::kImu, dds::profile::kStreamReaderBestEffort,
      [&](const rotorguard::ImuSample&, const dds::fdds::SampleInfo&) { monitor_imu.n.fetch_add(1); });
  std::mutex m;
  std::map<std::uint32_t, int> worst;  // vehicle -> highest FaultCondition seen
  std::atomic<int> reactions_1{0}, reactions_2{0};
  auto events = monitor->reader<rotorguard::VehicleEvent>(
      dds::stream::kVehicleEvent, dds::profile::kLatchedReader,
      [&](const rotorguard::VehicleEvent& e, const dds::fdds::SampleInfo&) {
        if (e.kind() == rotorguard::EVENT_REACTION) (e.vehicle_id() == 1 ? reactions_1 : reactions_2).fetch_add(1);
      });
  // The inference's identity: its alarm for vehicle 2 is a real one.
  auto inference = std::make_unique<dds::Participant>(options("security-test-inference", pki, "inference"));
  dds::Writer<rotorguard::Detection> legit =
      inference->writer<rotorguard::Detection>(dds::stream::kDetection, dds::profile::kDetectionWriter);
  auto truth = monitor->reader<rotorguard::GroundTruth>(
      dds::stream::kGroundTruth, dds::profile::kStreamReaderBestEffort,
      [&](const rotorguard::GroundTruth& g, const dds::fdds::SampleInfo&) {
        std::lock_guard<std::mutex> lock(m);
        int& w = worst[g.vehicle_id()];
        w = std::max(w, static_cast<int>(g.condition()));
      });

  // The intruders: each reads the IMU and, latched, commands a rotor
  // failure of vehicle 1 at 1 s.
  rotorguard::FaultCommand forged;
  forged.vehicle_id(1);
  forged.event_id(0);
  forged.condition(rotorguard::CONDITION_FAILURE);
  forged.rotor(1);
  forged.severity(1.0);
  forged.onset_ns(1'000'000'000ull);
  struct Intruder {
    std::unique_ptr<dds::Participant> reading, writing, detecting;
    ImuCount imu;
    dds::Writer<rotorguard::FaultCommand> faults;
    dds::Writer<rotorguard::Detection> detections;
  };
  // The foreign CA's identities read and publish what its own permissions
  // let them: its inference reads the IMU, its fault injector commands.
  std::map<std::string, Intruder> intruders;
  for (const auto& [name, security, reader_identity, writer_identity] :
       {std::tuple<std::string, std::string, std::string, std::string>{"no-security", "", "", ""},
        {"foreign-ca", foreign, "inference", "fault-injector"}}) {
    Intruder& in = intruders[name];
    in.reading = std::make_unique<dds::Participant>(options("intruder-" + name + "-reader", security, reader_identity));
    in.writing = std::make_unique<dds::Participant>(options("intruder-" + name + "-writer", security, writer_identity));
    ImuCount& count = in.imu;
    in.imu.reader = in.reading->reader<rotorguard::ImuSample>(
        dds::stream::kImu, dds::profile::kStreamReaderBestEffort,
        [&count](const rotorguard::ImuSample&, const dds::fdds::SampleInfo&) { count.n.fetch_add(1); });
    in.faults = in.writing->writer<rotorguard::FaultCommand>(dds::stream::kFaultCommand, dds::profile::kLatchedWriter);
    EXPECT_TRUE(in.faults.write(forged)) << name;
    in.detecting = std::make_unique<dds::Participant>(
        options("intruder-" + name + "-detector", security, security.empty() ? "" : "inference"));
    in.detections = in.detecting->writer<rotorguard::Detection>(dds::stream::kDetection, dds::profile::kDetectionWriter);
  }
  // Their forged alarms, every 5 ms until the flight is over.
  std::atomic<bool> flown{false};
  std::thread forger([&] {
    rotorguard::Detection alarm;
    alarm.state(rotorguard::DETECTION_ALARM);
    alarm.alarm_condition(rotorguard::CONDITION_FAILURE);
    alarm.alarm_rotor(1);
    alarm.condition(rotorguard::CONDITION_FAILURE);
    alarm.rotor(1);
    for (std::uint64_t k = 0; !flown.load(); ++k) {
      alarm.seq(k);
      alarm.stamp_ns(k * 5'000'000ull);
      for (auto& [name, in] : intruders) {
        for (std::uint32_t v : {1u, 2u}) {
          alarm.vehicle_id(v);
          in.detections.write(alarm);
        }
      }
      alarm.vehicle_id(2);
      legit.write(alarm);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  // A valid certificate without the permission: its own participant refuses
  // both, at the reader's and the writer's creation.
  {
    dds::Participant controller_identity(options("intruder-controller-identity", pki, "controller"));
    EXPECT_THROW(controller_identity.reader<rotorguard::ImuSample>(
                     dds::stream::kImu, dds::profile::kStreamReaderBestEffort,
                     [](const rotorguard::ImuSample&, const dds::fdds::SampleInfo&) {}),
                 std::runtime_error);
    EXPECT_THROW(controller_identity.writer<rotorguard::FaultCommand>(dds::stream::kFaultCommand,
                                                                      dds::profile::kLatchedWriter),
                 std::runtime_error);
    EXPECT_THROW(controller_identity.writer<rotorguard::Detection>(dds::stream::kDetection,
                                                                   dds::profile::kDetectionWriter),
                 std::runtime_error);
  }
  // And so does a real fault injector started with it, with a clear error.
  {
    Fleet fleet(dir, std::stoi(d));
    Child& wrong = fleet.start("rotorguard-fault-injector", {"--scenario", scenario, "--security", pki, "--identity",
                       "controller"}, "wrong-injector");
    const auto r = wrong.wait(std::chrono::seconds(20));
    EXPECT_TRUE(r.exited && r.code != 0) << wrong.log();
    EXPECT_NE(wrong.log().find("fault_command"), std::string::npos) << wrong.log();
  }

  {
    Fleet fleet(dir, std::stoi(d));
    Child& controller = fleet.start("rotorguard-controller", {"--config", ctl_cfg, "--security", pki, "--log-level",
                            "warn", "--fault-reaction", "true"}, "controller");
    Child& injector = fleet.start("rotorguard-fault-injector", {"--scenario", scenario, "--security", pki}, "injector");
    Child& plant = fleet.start("rotorguard-plant", {"--config", plant_cfg, "--security", pki, "--status-period", "0",
                       "--wait-injector", "--wait-imu-readers", "1"}, "plant");
    const auto r = plant.wait(std::chrono::seconds(60));
    EXPECT_TRUE(r.exited && r.code == 0) << plant.log();
    injector.signal(SIGINT);
    controller.signal(SIGINT);
    EXPECT_EQ(injector.wait(std::chrono::seconds(10)).code, 0) << injector.log();
    EXPECT_EQ(controller.wait(std::chrono::seconds(10)).code, 0) << controller.log();
    EXPECT_EQ(controller.log().find("vehicle 1: t="), std::string::npos) << controller.log();
  }
  flown.store(true);
  forger.join();
  EXPECT_EQ(reactions_1.load(), 0) << "the controller reacted to a forged detection";
  EXPECT_EQ(reactions_2.load(), 1) << "the inference identity's alarm was not acted on (once)";

  // 500 Hz of vehicle 1 for 6 s and of vehicle 2 until it crashed at about
  // 3 s: 4500 samples, read best effort by the monitor's identity (4501
  // here; a slow machine may lose some).
  EXPECT_GT(monitor_imu.n.load(), 1000u);
  for (const auto& [name, in] : intruders) EXPECT_EQ(in.imu.n.load(), 0u) << name << " read the IMU";
  {
    std::lock_guard<std::mutex> lock(m);
    EXPECT_EQ(worst[2], static_cast<int>(rotorguard::CONDITION_FAILURE)) << "the legitimate fault was not applied";
    ASSERT_EQ(worst.count(1), 1u) << "no ground truth of vehicle 1 read";
    EXPECT_EQ(worst[1], static_cast<int>(rotorguard::CONDITION_HOVER)) << "an intruder's fault command was applied";
  }
  truth.reset();
  events.reset();
  legit = {};
  inference.reset();
  monitor_imu.reader.reset();
  monitor.reset();
  intruders.clear();
}

}  // namespace
}  // namespace rotorguard::testing
