// The plant, the controller, rotorguard-inference and the recorder on four
// hosts: network namespaces, each joined by a veth pair to a bridge in a fifth,
// on the private addresses 10.77.0.1-4/24, all made and removed by the test.
// Fast DDS runs over UDP only, with the shipped config/dds/multi-host.xml
// (unicast to the listed peers; without a route there is no multicast) or
// config/dds/discovery-server.xml (a Fast DDS Discovery Server on host 1),
// selected as Fast DDS users select profiles: FASTRTPS_DEFAULT_PROFILES_FILE.
// Needs root (CAP_NET_ADMIN) and iproute2; skipped without them.
#include <gtest/gtest.h>

#include <SQLiteCpp/SQLiteCpp.h>
#include <unistd.h>

#include <cstdlib>
#include <memory>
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

// The environment that selects a shipped participant profile, on domain 70.
std::vector<std::string> profile_env(const std::string& profile) {
  return {"FASTRTPS_DEFAULT_PROFILES_FILE=" + source("config/dds/" + profile), "ROTORGUARD_DOMAIN_ID=70"};
}

// One lockstep run with one vehicle over the four hosts; the recording's IMU
// and detection counts.
struct HostsRun {
  int plant = -1, recorder = -1, inference = -1;
  long long imu = 0, detections = 0, flights = 0;
  std::string logs;
};

HostsRun run_over_hosts(const Hosts& hosts, const TempDir& dir, const std::string& profile, bool discovery_server) {
  const std::vector<std::string> env = profile_env(profile);
  const std::string plant_cfg = dir.file("plant.yaml", plant_yaml(4.0, 1, 1, 30));
  const std::string ctl_cfg = dir.file("controller.yaml", controller_yaml());
  const std::string rec = dir.path(profile + ".sqlite");
  HostsRun r;
  std::unique_ptr<Child> server;
  if (discovery_server) {
    server = std::make_unique<Child>(
        hosts.on(1, {"/usr/bin/fast-discovery-server", "-i", "0", "-l", Hosts::address(1), "-p", "11811"}),
        dir.path("server.log"));
  }
  {
    Fleet fleet(dir, -1, env);  // the domain: the profile's environment
    const auto host = [&](int i) { return [&hosts, i](std::vector<std::string> argv) { return hosts.on(i, argv); }; };
    Child& recorder = fleet.via(host(4)).recorder(rec);
    Child& inference = fleet.via(host(3)).start(
        "rotorguard-inference",
        {"--model", source("config/models/default.rgm"), "--wait-detection-readers", "1", "--when-full", "wait"});
    Child& controller = fleet.via(host(2)).controller(ctl_cfg);
    Child& plant = fleet.via(host(1)).plant(plant_cfg, {"--wait-imu-readers", "1", "--wait-recorders", "1"});
    r.plant = plant.wait(std::chrono::seconds(120)).code;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    inference.signal(SIGINT);
    r.inference = inference.wait(std::chrono::seconds(20)).code;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    recorder.signal(SIGINT);
    r.recorder = recorder.wait(std::chrono::seconds(30)).code;
    controller.signal(SIGTERM);
    controller.wait(std::chrono::seconds(10));
    r.logs = plant.log() + controller.log() + inference.log() + recorder.log();
  }
  if (server) {
    server->signal(SIGINT);
    server->wait(std::chrono::seconds(10));
    r.logs += server->log();
  }
  if (r.recorder == 0) {
    SQLite::Database db(rec, SQLite::OPEN_READONLY);
    rotorguard::recording::expand_streams(db);
    r.imu = db.execAndGet("SELECT count(*) FROM imu").getInt64();
    r.detections = db.execAndGet("SELECT count(*) FROM detections").getInt64();
    r.flights = db.execAndGet("SELECT count(*) FROM flights").getInt64();
  }
  return r;
}

void expect_complete(const HostsRun& r) {
  EXPECT_EQ(r.plant, 0) << r.logs;
  EXPECT_EQ(r.inference, 0) << r.logs;
  EXPECT_EQ(r.recorder, 0) << r.logs;
  EXPECT_EQ(r.flights, 1);
  EXPECT_EQ(r.imu, 2000) << r.logs;         // 4 s at 500 Hz, every sample over the hosts
  EXPECT_EQ(r.detections, 2000) << r.logs;  // one detection per IMU sample, from host 3 to host 4
}

TEST(MultiHost, FourHostsOverUnicastPeers) {
  Hosts hosts;
  if (!hosts.ok()) GTEST_SKIP() << "needs root and iproute2 to make network namespaces";
  TempDir dir;
  expect_complete(run_over_hosts(hosts, dir, "multi-host.xml", false));
}

TEST(MultiHost, FourHostsThroughADiscoveryServer) {
  Hosts hosts;
  if (!hosts.ok()) GTEST_SKIP() << "needs root and iproute2 to make network namespaces";
  TempDir dir;
  expect_complete(run_over_hosts(hosts, dir, "discovery-server.xml", true));
}

// Without its server a client finds nobody: the plant waits for its readers
// and gives up, which shows that the discovery above went through the server.
TEST(MultiHost, DiscoveryServerClientsFindNobodyWithoutTheServer) {
  Hosts hosts;
  if (!hosts.ok()) GTEST_SKIP() << "needs root and iproute2 to make network namespaces";
  TempDir dir;
  const std::vector<std::string> env = profile_env("discovery-server.xml");
  const std::string plant_cfg = dir.file("plant.yaml", plant_yaml(1.0, 1, 1, 3));
  const std::string ctl_cfg = dir.file("controller.yaml", controller_yaml());
  Fleet fleet(dir, -1, env);
  Child& controller = fleet.via([&](std::vector<std::string> argv) { return hosts.on(2, argv); }).controller(ctl_cfg);
  Child& plant = fleet.via([&](std::vector<std::string> argv) { return hosts.on(1, argv); }).plant(plant_cfg);
  const ExitStatus st = plant.wait(std::chrono::seconds(60));
  EXPECT_NE(st.code, 0) << plant.log();
  EXPECT_NE(plant.log().find("controller"), std::string::npos) << plant.log();
  controller.signal(SIGTERM);
  controller.wait(std::chrono::seconds(10));
}

}  // namespace
}  // namespace rotorguard::testing
