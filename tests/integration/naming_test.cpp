// Two fleets on one DDS domain, told apart by their topic prefix alone: a
// fault command published under one prefix reaches that fleet's readers and
// no other's (real processes: rotorguard-fault-injector, rotorguard-echo).
// And what rotorguard-echo prints of a topic a test writer publishes: the
// fault status as JSON lines with its fields and per-vehicle counts, and text
// that JSON must escape.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <thread>
#include <string>
#include <utility>
#include <vector>

#include "dds/participant.hpp"
#include "dds/types.hpp"
#include "jsonl.hpp"
#include "fleet.hpp"
#include "process.hpp"
#include "shm_clean.hpp"

namespace rotorguard::testing {
namespace {

int samples_in(const std::string& log) {
  int n = 0;
  for (std::size_t at = 0; (at = log.find("\"vehicle_id\"", at)) != std::string::npos; ++at) ++n;
  return n;
}

TEST(Naming, ATopicPrefixSeparatesTwoFleetsOnOneDomain) {
  TempDir dir;
  const std::string d = "72";
  const std::string scenario = dir.file(
      "scenario.yaml", "name: fleet-a\nevents:\n  - {vehicle: 3, fault: {condition: failure, rotor: 2, onset: 5.0}}\n");
  Fleet fleet(dir, std::stoi(d));
  Child& injector = fleet.start("rotorguard-fault-injector", {"--scenario", scenario, "--topic-prefix", "fleet-a/"},
                        "injector");
  // The injector's commands are transient-local: readers that join later get them.
  const auto echo = [&](const std::string& prefix, const std::string& log) {
    std::vector<std::string> argv = {bin("rotorguard-echo"), "fault_command", "--reliable", "--seconds", "4", "--domain", d};
    if (!prefix.empty()) argv.insert(argv.end(), {"--topic-prefix", prefix});
    return std::make_unique<Child>(argv, dir.path(log));
  };
  auto a = echo("fleet-a/", "a.log"), b = echo("fleet-b/", "b.log"), plain = echo("", "plain.log");
  const std::vector<std::string> env_prefix = {"ROTORGUARD_TOPIC_PREFIX=fleet-a/"};
  Child from_env({bin("rotorguard-echo"), "fault_command", "--reliable", "--seconds", "4", "--domain", d},
                 dir.path("env.log"), env_prefix);
  for (Child* c : {a.get(), b.get(), plain.get(), &from_env}) EXPECT_EQ(c->wait(std::chrono::seconds(30)).code, 0) << c->log();
  injector.signal(SIGTERM);
  EXPECT_EQ(injector.wait(std::chrono::seconds(10)).code, 0) << injector.log();
  EXPECT_EQ(samples_in(a->log()), 1) << a->log();
  EXPECT_EQ(samples_in(from_env.log()), 1) << from_env.log();
  EXPECT_EQ(samples_in(b->log()), 0) << b->log();
  EXPECT_EQ(samples_in(plain->log()), 0) << plain->log();

  // A prefix that is not one is refused with its reason.
  Child& bad = fleet.start("rotorguard-echo", {"fault_command", "--seconds", "1", "--topic-prefix", "no spaces"},
                   "bad");
  EXPECT_EQ(bad.wait(std::chrono::seconds(10)).code, 1);
  EXPECT_NE(bad.log().find("--topic-prefix: 'no spaces' is not a topic prefix"), std::string::npos) << bad.log();
}

// A participant of this process on `domain`, as a service's.
dds::ParticipantOptions writer_options(int domain) {
  dds::ParticipantOptions o;
  o.domain_id = domain;
  o.name = "echo-test-writer";
  return o;
}

// rotorguard-echo fault_status reads it latched (reliable, transient-local):
// it gets each vehicle's latest written before it started, then what follows,
// every field as written; --count counts them per vehicle.
TEST(Echo, PrintsTheFaultStatusAsJsonLinesWithItsFieldsAndCountsIt) {
  constexpr int kDomain = 73;
  ShmCleanup cleanup(kDomain);
  TempDir dir;
  dds::Participant p(writer_options(kDomain));
  dds::Writer<FaultStatus> w = p.writer<FaultStatus>(dds::stream::kFaultStatus, dds::profile::kLatchedWriter);
  EXPECT_EQ(w.raw()->get_topic()->get_name(), "rotorguard/fault_status");
  FaultStatus alarm;  // vehicle 3: motor 2 failed, held
  alarm.vehicle_id(3), alarm.timestamp(987'654'321), alarm.stamp_ns(7'000'000'000), alarm.seq(3500);
  alarm.motor_failure_mask(0x2);
  alarm.rotor_condition({CONDITION_HOVER, CONDITION_FAILURE, CONDITION_HOVER, CONDITION_HOVER});
  alarm.rotor_confidence({0.0125f, 0.96875f, 0.015f, 0.004f});
  alarm.state(DETECTION_ALARM), alarm.alarm_condition(CONDITION_FAILURE), alarm.alarm_rotor(2), alarm.changed(true);
  FaultStatus nominal;  // vehicle 5: nominal, the periodic one
  nominal.vehicle_id(5), nominal.timestamp(6'500'000), nominal.stamp_ns(6'500'000'000), nominal.seq(3250);
  nominal.rotor_confidence({0.001f, 0.002f, 0.003f, 0.004f});
  nominal.state(DETECTION_NOMINAL), nominal.changed(false);
  FaultStatus odd;  // vehicle 7: a confidence that is no number still makes valid JSON (null)
  odd.vehicle_id(7), odd.rotor_confidence({std::numeric_limits<float>::quiet_NaN(), 0, 0, 0});
  ASSERT_TRUE(w.write(alarm));
  ASSERT_TRUE(w.write(nominal));
  ASSERT_TRUE(w.write(odd));

  const std::string d = std::to_string(kDomain), out = dir.path("fault_status.jsonl");
  Fleet fleet(dir, std::stoi(d));
  Child& json = fleet.start("rotorguard-echo", {"fault_status", "--seconds", "4", "--out", out}, "echo");
  Child& count = fleet.start("rotorguard-echo", {"fault_status", "--count", "--seconds", "4"}, "count");
  ASSERT_TRUE(dds::wait_until([&] { return w.matched() == 2; }, std::chrono::seconds(10))) << w.matched();
  FaultStatus later = nominal;  // vehicle 5, 100 ms on: live, after what the readers got as late joiners
  later.timestamp(6'600'000), later.stamp_ns(6'600'000'000), later.seq(3300);
  ASSERT_TRUE(w.write(later));
  EXPECT_EQ(json.wait(std::chrono::seconds(30)).code, 0) << json.log();
  EXPECT_EQ(count.wait(std::chrono::seconds(30)).code, 0) << count.log();

  std::map<std::pair<std::uint32_t, std::uint64_t>, nlohmann::json> by_key;  // (vehicle, seq)
  std::vector<std::uint64_t> seqs_of_5;
  each_line(out, [&](const nlohmann::json& j) {  // throws on a line that is not JSON
    by_key[{j.at("vehicle_id").get<std::uint32_t>(), j.at("seq").get<std::uint64_t>()}] = j;
    if (j["vehicle_id"] == 5) seqs_of_5.push_back(j["seq"]);
  });
  ASSERT_EQ(by_key.size(), 4u) << json.log();
  ASSERT_EQ(by_key.count({3, 3500}), 1u);
  const nlohmann::json& a = by_key.at({3, 3500});
  EXPECT_EQ(a["timestamp"], 987'654'321u);
  EXPECT_EQ(a["stamp_ns"], 7'000'000'000u);
  EXPECT_EQ(a["motor_failure_mask"], 2);
  EXPECT_EQ(a["rotor_condition"], nlohmann::json::array({0, 5, 0, 0}));  // CONDITION_FAILURE on motor 2
  ASSERT_EQ(a["rotor_confidence"].size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(a["rotor_confidence"][k].get<float>(), alarm.rotor_confidence()[k]) << "motor " << k + 1;
  }
  EXPECT_EQ(a["state"], 2);  // DETECTION_ALARM
  EXPECT_EQ(a["alarm_condition"], 5);
  EXPECT_EQ(a["alarm_rotor"], 2);
  EXPECT_EQ(a["changed"], true);
  ASSERT_EQ(by_key.count({5, 3250}), 1u);
  const nlohmann::json& n = by_key.at({5, 3250});
  EXPECT_EQ(n["motor_failure_mask"], 0);
  EXPECT_EQ(n["rotor_condition"], nlohmann::json::array({0, 0, 0, 0}));
  EXPECT_EQ(n["state"], 1);
  EXPECT_EQ(n["alarm_rotor"], 0);
  EXPECT_EQ(n["changed"], false);
  EXPECT_EQ(by_key.count({5, 3300}), 1u);
  EXPECT_EQ(seqs_of_5, (std::vector<std::uint64_t>{3250, 3300})) << "a vehicle's in order";
  ASSERT_EQ(by_key.count({7, 0}), 1u);
  EXPECT_TRUE(by_key.at({7, 0})["rotor_confidence"][0].is_null());

  const std::string c = count.log();
  EXPECT_NE(c.find("vehicle 3: 1 samples"), std::string::npos) << c;
  EXPECT_NE(c.find("vehicle 5: 2 samples"), std::string::npos) << c;
  EXPECT_NE(c.find("vehicle 7: 1 samples"), std::string::npos) << c;
  EXPECT_NE(c.find("total: 4 samples, 0 out of order"), std::string::npos) << c;
}

// Text a sample carries (a vehicle event's detail) with quotes, a backslash,
// a line break and a byte that is not UTF-8 still makes one JSON line.
TEST(Echo, EscapesTheTextASampleCarries) {
  constexpr int kDomain = 74;
  ShmCleanup cleanup(kDomain);
  TempDir dir;
  dds::Participant p(writer_options(kDomain));
  dds::Writer<VehicleEvent> w = p.writer<VehicleEvent>(dds::stream::kVehicleEvent, dds::profile::kLatchedWriter);
  VehicleEvent e;
  e.vehicle_id(4), e.stamp_ns(123), e.detail("hit \"the\" wall\\\n\tat 3 m/s \xff");
  ASSERT_TRUE(w.write(e));
  const std::string out = dir.path("event.jsonl");
  Fleet fleet(dir, kDomain);
  Child& echo = fleet.start("rotorguard-echo", {"vehicle_event", "--seconds", "3", "--out", out}, "echo");
  EXPECT_EQ(echo.wait(std::chrono::seconds(30)).code, 0) << echo.log();
  std::vector<nlohmann::json> lines;
  each_line(out, [&](const nlohmann::json& j) { lines.push_back(j); });
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0]["vehicle_id"], 4);
  EXPECT_EQ(lines[0]["detail"], "hit \"the\" wall\\\n\tat 3 m/s \xef\xbf\xbd");  // the stray byte: U+FFFD
}

// A campaign's pairs on one domain: a controller with --plant-id reads the
// state batches through a content filter on plant_id, which drops another
// plant's on arrival from the key's bytes, never decoded. Two writers publish
// batches of plants 11 and 12; the filtered reader takes 11's alone, an
// unfiltered one both.
TEST(Pairs, AFilteredReaderGetsItsOwnPlantsBatchesAlone) {
  const int domain = 59;
  const ShmCleanup cleanup(domain);
  dds::ParticipantOptions po;
  po.domain_id = domain;
  po.name = "pairs-test";
  dds::Participant p(po);
  std::mutex m;
  std::map<std::uint32_t, int> own, all;
  auto filtered = p.reader<rotorguard::StateBatch>(
      dds::stream::kStateBatch, dds::profile::kCommandReader,
      [&](const rotorguard::StateBatch& b, const dds::fdds::SampleInfo&) {
        std::lock_guard<std::mutex> lock(m);
        ++own[b.plant_id()];
      },
      dds::VehicleSet::parse("11", "--plant-id"));
  auto unfiltered = p.reader<rotorguard::StateBatch>(
      dds::stream::kStateBatch, dds::profile::kCommandReader,
      [&](const rotorguard::StateBatch& b, const dds::fdds::SampleInfo&) {
        std::lock_guard<std::mutex> lock(m);
        ++all[b.plant_id()];
      });
  dds::Participant w11(po), w12(po);
  auto a = w11.writer<rotorguard::StateBatch>(dds::stream::kStateBatch, dds::profile::kCommandWriter);
  auto b = w12.writer<rotorguard::StateBatch>(dds::stream::kStateBatch, dds::profile::kCommandWriter);
  ASSERT_TRUE(dds::wait_until([&] { return a.matched() == 2 && b.matched() == 2; }, std::chrono::seconds(20)));
  rotorguard::StateBatch batch;
  batch.states().resize(3);
  for (int i = 0; i < 20; ++i) {
    batch.stamp_ns(static_cast<std::uint64_t>(i) * 4'000'000ull);
    batch.plant_id(11);
    ASSERT_TRUE(a.write(batch));
    batch.plant_id(12);
    ASSERT_TRUE(b.write(batch));
  }
  ASSERT_TRUE(dds::wait_until(
      [&] {
        std::lock_guard<std::mutex> lock(m);
        return all[11] == 20 && all[12] == 20 && own[11] == 20;
      },
      std::chrono::seconds(20)));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // a stray batch of plant 12 would be in by now
  std::lock_guard<std::mutex> lock(m);
  EXPECT_EQ(own.count(12), 0u) << own[12] << " batches of another plant reached the filtered reader";
  EXPECT_EQ(own[11], 20);
}

}  // namespace
}  // namespace rotorguard::testing
