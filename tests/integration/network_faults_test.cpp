// Network faults: the plant and controller on host 1, the fault injector on
// host 2, rotorguard-inference (best effort, sensor-data QoS) and the
// recorder on host 3 (network namespaces on one bridge, UDP only through
// config/dds/multi-host.xml; the recorder beside inference, so that every
// detection is recorded and the accuracy counts them all), one lockstep run
// over clean links and one with 10% of the UDP packets of hosts 2-3 dropped
// both ways on their links, plus 20 ms of delay
// jitter where the kernel has tc netem (this one has not: the loss then comes
// from nftables alone, and the test says so). The reliable topics lose
// nothing (the fault commands reach the plant, the recorder has every IMU and
// ground-truth sample), and the live detections' accuracy against the truth
// is measured over both links.
#include <gtest/gtest.h>

#include <SQLiteCpp/SQLiteCpp.h>

#include <cstdio>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "fleet.hpp"
#include "hosts.hpp"
#include "process.hpp"
#include "run_configs.hpp"
#include "recording/streams.hpp"

namespace rotorguard::testing {
namespace {

constexpr int kVehicles = 2;
constexpr double kDuration = 8.0;
constexpr long long kImu = static_cast<long long>(kDuration * 500) * kVehicles;

struct LinkRun {
  int plant = -1, recorder = -1, inference = -1;
  long long imu = 0, truth = 0, faults = 0, faulted_truth = 0, classified = 0, correct = 0;
  std::string inference_done, logs;
  double accuracy() const { return classified ? double(correct) / double(classified) : 0.0; }
};

// Rows of the faults table of a recording being written; 0 while it cannot be read.
long long recorded_faults(const std::string& path) {
  try {
    SQLite::Database db(path, SQLite::OPEN_READONLY);
    rotorguard::recording::expand_streams(db);
    db.setBusyTimeout(1000);
    return db.execAndGet("SELECT count(*) FROM faults").getInt64();
  } catch (const std::exception&) {
    return 0;
  }
}

LinkRun run_over(const Hosts& hosts, const TempDir& dir, const std::string& name) {
  const std::vector<std::string> env = {"FASTRTPS_DEFAULT_PROFILES_FILE=" + source("config/dds/multi-host.xml"),
                                        "ROTORGUARD_DOMAIN_ID=81"};
  const std::string plant_cfg = dir.file(name + "-plant.yaml", plant_yaml(kDuration, kVehicles, 1, 60));
  const std::string ctl_cfg = dir.file(name + "-controller.yaml", controller_yaml());
  const std::string scenario = dir.file(
      name + "-scenario.yaml",
      "name: lossy\nevents:\n  - {vehicle: 1, fault: {condition: abrupt, rotor: 2, severity: 0.6, onset: 3.0}}\n"
      "  - {vehicle: 2, fault: {condition: destabilize, rotor: 3, severity: 0.8, onset: 4.0}}\n");
  const std::string rec = dir.path(name + ".sqlite");
  LinkRun r;
  {
    Fleet fleet(dir, -1, env);  // the domain: the environment's
    const auto host = [&](int i) { return [&hosts, i](std::vector<std::string> argv) { return hosts.on(i, argv); }; };
    Child& recorder = fleet.via(host(3)).start("rotorguard-recorder", {"--out", rec}, name + "-recorder");
    Child& inference = fleet.start("rotorguard-inference",
                                   {"--model", source("config/models/default.rgm"), "--best-effort", "--fill-max", "8",
                                    "--wait-detection-readers", "1",
                                    // In lockstep the stream stops while the recorder's reliable reader
                                    // catches up over its lossy link (seconds, now and then): that is the
                                    // clock waiting, not a vehicle gone, so it is not forgotten.
                                    "--forget-after", "60"},
                                   name + "-inference");
    Child& injector =
        fleet.via(host(2)).start("rotorguard-fault-injector", {"--scenario", scenario}, name + "-injector");
    Child& controller = fleet.via(host(1)).start("rotorguard-controller",
                                                 {"--config", ctl_cfg, "--log-level", "warn"}, name + "-controller");
    // --start-delay: the plant sees the inference's reader before the
    // inference sees the plant's writer; over the lossy link that can be
    // seconds (its discovery data lost and resent), and the 8 s flight takes
    // 2 s of wall time in lockstep: without the wait the best-effort reader
    // got none of it in some runs.
    Child& plant = fleet.start("rotorguard-plant",
                               {"--config", plant_cfg, "--status-period", "0", "--wait-imu-readers", "1",
                                "--wait-recorders", "1", "--wait-injector", "--start-delay", "8"},
                               name + "-plant");
    r.plant = plant.wait(std::chrono::seconds(240)).code;
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // the last retransmissions
    // Reliable means delivered, not delivered in time: over two lossy links the
    // recorder can match the injector's transient-local writer only after the
    // flights (discovery packets are lost too). Wait for the two fault commands
    // in its file (it commits every 0.5 s), up to 30 s, before stopping it.
    for (int i = 0; i < 120 && recorded_faults(rec) < 2; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
    inference.signal(SIGINT);
    r.inference = inference.wait(std::chrono::seconds(20)).code;
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));
    recorder.signal(SIGINT);
    r.recorder = recorder.wait(std::chrono::seconds(60)).code;
    injector.signal(SIGINT);
    controller.signal(SIGTERM);
    injector.wait(std::chrono::seconds(10));
    controller.wait(std::chrono::seconds(10));
    std::smatch m;
    const std::string inf = inference.log();
    if (std::regex_search(inf, m, std::regex("done: [^\n]*"))) r.inference_done = m.str();
    r.logs = plant.log() + injector.log() + inf + recorder.log();
  }
  if (r.recorder != 0) return r;
  SQLite::Database db(rec, SQLite::OPEN_READONLY);
  rotorguard::recording::expand_streams(db);
  const auto count = [&](const std::string& sql) { return db.execAndGet(sql).getInt64(); };
  r.imu = count("SELECT count(*) FROM imu");
  r.truth = count("SELECT count(*) FROM ground_truth");
  r.faults = count("SELECT count(*) FROM faults");
  r.faulted_truth = count("SELECT count(DISTINCT flight) FROM ground_truth WHERE condition != 'hover'");
  // The live detections against the truth of their sample, once warmed up.
  const std::string joined =
      " FROM detections d JOIN ground_truth g ON g.flight = d.flight AND g.seq = d.seq WHERE d.state != 'warming_up'";
  r.classified = count("SELECT count(*)" + joined);
  r.correct = count("SELECT count(*)" + joined +
                    " AND d.label = CASE WHEN g.condition = 'hover' THEN 'hover' ELSE 'rotor ' || g.rotor || ' ' || "
                    "replace(g.condition, '_', ' ') END");
  return r;
}

TEST(NetworkFaults, TenPercentLossLosesNoReliableSampleAndInferenceDegradesGracefully) {
  Hosts hosts;
  if (!hosts.ok()) GTEST_SKIP() << "needs root and iproute2 to make network namespaces";
  TempDir dir;
  const LinkRun clean = run_over(hosts, dir, "clean");
  bool jitter = true;
  for (int h = 2; h <= 3; ++h) {
    if (!hosts.netem(h, "delay 20ms 20ms loss 10%")) {
      jitter = false;
      ASSERT_TRUE(hosts.drop_udp(h, 10)) << "neither tc netem nor nftables could impair host " << h;
    }
  }
  std::printf("impairment: %s\n", jitter ? "tc netem: 10% loss, 20 ms +- 20 ms delay, both ways"
                                         : "nftables: 10% of UDP packets dropped, both ways (no sch_netem in this "
                                           "kernel: no delay jitter)");
  const LinkRun lossy = run_over(hosts, dir, "lossy");
  for (const LinkRun* r : {&clean, &lossy}) {
    const char* which = r == &clean ? "clean" : "lossy";
    EXPECT_EQ(r->plant, 0) << which << "\n" << r->logs;
    EXPECT_EQ(r->inference, 0) << which << "\n" << r->logs;
    EXPECT_EQ(r->recorder, 0) << which << "\n" << r->logs;
    // Reliable: every sample and command, over either link.
    EXPECT_EQ(r->imu, kImu) << which;
    EXPECT_EQ(r->truth, kImu) << which;
    EXPECT_EQ(r->faults, 2) << which << ": the fault commands";
    EXPECT_EQ(r->faulted_truth, 2) << which << ": both faults applied by the plant";
    std::printf("%s: %lld of %lld classified detections right (accuracy %.4f); inference %s\n", which, r->correct,
                r->classified, r->accuracy(), r->inference_done.c_str());
  }
  // Graceful: the windows go on through the losses (a restart at every two
  // lost in a row would leave most of them warming up), and the accuracy
  // stays well above chance (measured: 0.79-0.85 against 0.99 clean; the
  // run-to-run spread is wide, the bound is loose).
  EXPECT_GE(lossy.classified, clean.classified * 8 / 10);
  EXPECT_GE(lossy.accuracy(), clean.accuracy() - 0.30);
}

}  // namespace
}  // namespace rotorguard::testing
