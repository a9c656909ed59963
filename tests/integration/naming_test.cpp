// Two fleets on one DDS domain, told apart by their topic prefix alone: a
// fault command published under one prefix reaches that fleet's readers and
// no other's (real processes: rotorguard-fault-injector, rotorguard-echo).
#include <gtest/gtest.h>

#include <string>

#include "process.hpp"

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
  Child injector({bin("rotorguard-fault-injector"), "--scenario", scenario, "--domain", d, "--topic-prefix", "fleet-a/"},
                 dir.path("injector.log"));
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
  Child bad({bin("rotorguard-echo"), "fault_command", "--seconds", "1", "--domain", d, "--topic-prefix", "no spaces"},
            dir.path("bad.log"));
  EXPECT_EQ(bad.wait(std::chrono::seconds(10)).code, 1);
  EXPECT_NE(bad.log().find("--topic-prefix: 'no spaces' is not a topic prefix"), std::string::npos) << bad.log();
}

}  // namespace
}  // namespace rotorguard::testing
