// A latched (reliable, transient-local) stream read by a late joiner whose
// first reader never delivers the writer's history: the wait that renews its
// reader per slice (dds::wait_saying with Participant::renew) gets it from the
// new reader, as the plant and the controller do while they wait for the
// fault injector's scenario. Fast DDS 2.9 loses that history now and then on
// its own; here the first reader's callback drops what it gets, so the loss
// happens every time. Real participants on one host.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <vector>

#include "dds/participant.hpp"
#include "dds/types.hpp"
#include "shm_clean.hpp"

namespace rotorguard::testing {
namespace {

constexpr int kDomain = 107;

dds::ParticipantOptions options(const char* name) {
  dds::ParticipantOptions o;
  o.domain_id = kDomain;
  o.name = name;
  return o;
}

TEST(Latched, ARenewedReaderGetsTheHistoryItsFirstReaderLost) {
  ShmCleanup cleanup(kDomain);
  dds::Participant injector(options("latched-test-writer"));
  dds::Writer<rotorguard::ScenarioManifest> w =
      injector.writer<rotorguard::ScenarioManifest>(dds::stream::kScenario, dds::profile::kLatchedWriter);
  rotorguard::ScenarioManifest m;
  m.injector_id(7), m.name("latched-test"), m.fault_events(3), m.gain_events(2);
  ASSERT_TRUE(w.write(m));

  dds::Participant late(options("latched-test-reader"));
  std::atomic<int> dropped{0}, got{0}, renewals{0};
  std::atomic<std::uint32_t> fault_events{0};
  auto reader = late.reader<rotorguard::ScenarioManifest>(
      dds::stream::kScenario, dds::profile::kLatchedReader,
      [&](const rotorguard::ScenarioManifest&, const dds::fdds::SampleInfo&) { ++dropped; });
  std::vector<std::unique_ptr<dds::Reader<rotorguard::ScenarioManifest>>> retired;
  const std::atomic<bool> stop{false};
  const auto renew = [&] {
    ++renewals;
    late.renew(reader, retired, dds::stream::kScenario, dds::profile::kLatchedReader,
               [&](const rotorguard::ScenarioManifest& s, const dds::fdds::SampleInfo&) {
                 fault_events = s.fault_events();
                 ++got;
               });
  };
  // The first slice passes with the history dropped; a renewed reader gets
  // it (on one host within the next slice; a renewed reader that lost it
  // too is renewed again).
  const bool ok = dds::wait_saying("the manifest", [&] { return got.load() > 0; }, std::chrono::seconds(30), stop,
                                   renew, std::chrono::seconds(2));
  EXPECT_TRUE(ok) << "dropped " << dropped << ", got " << got << ", renewals " << renewals;
  EXPECT_GE(renewals.load(), 1);
  EXPECT_EQ(retired.size(), std::size_t(renewals.load()));  // every reader replaced is kept (it still listens)
  EXPECT_EQ(fault_events.load(), 3u);
  EXPECT_LE(dropped.load(), 1);  // the first reader heard the one sample at most once
}

TEST(Latched, AWaitThatNeverHoldsRenewsOnEverySliceButTheLastAndGivesUp) {
  int renewals = 0;
  const std::atomic<bool> stop{false};
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(dds::wait_saying("nothing", [] { return false; }, std::chrono::milliseconds(250), stop,
                                [&] { ++renewals; }, std::chrono::milliseconds(50)));
  EXPECT_EQ(renewals, 4);  // after 50, 100, 150 and 200 ms; not after the last slice
  EXPECT_GE(std::chrono::steady_clock::now() - start, std::chrono::milliseconds(250));
  // A stop ends it at once, unrenewed.
  const std::atomic<bool> stopped{true};
  renewals = 0;
  EXPECT_FALSE(dds::wait_saying("nothing", [] { return false; }, std::chrono::seconds(60), stopped,
                                [&] { ++renewals; }, std::chrono::milliseconds(50)));
  EXPECT_EQ(renewals, 0);
}

}  // namespace
}  // namespace rotorguard::testing
