// The fault injector's rules without DDS: every event of a scenario goes out
// once, by kind and index, the manifest last and counting them.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "fault_injector/publication.hpp"

namespace rotorguard::fault_injector {
namespace {

scenario::Scenario two_faults_a_gain_and_a_wind() {
  scenario::Scenario s;
  s.name = "mixed";
  s.seed = 42;
  dynamics::RotorFault abrupt;
  abrupt.condition = dynamics::FaultCondition::kAbrupt;
  abrupt.rotor = 3;
  abrupt.severity = 0.4;
  abrupt.onset_s = 10.0;
  dynamics::RotorFault failure = abrupt;
  failure.condition = dynamics::FaultCondition::kFailure;
  failure.rotor = 2;
  failure.onset_s = 20.0;
  failure.duration_s = 1.5;
  s.events = {{7, abrupt}, {8, failure}};
  s.gains = {{7, 5.0, "soft", "name: soft\n"}};
  dynamics::WindParams w;
  w.speed = 4.0;
  s.winds = {{8, 2.0, w}};
  return s;
}

TEST(Publication, EveryEventOnceByKindAndIndexTheManifestLast) {
  const scenario::Scenario s = two_faults_a_gain_and_a_wind();
  const auto order = publication_order(s);
  ASSERT_EQ(order.size(), 5u);
  using K = Item::Kind;
  EXPECT_EQ(order[0].kind, K::kFault);
  EXPECT_EQ(order[0].event_id, 0u);
  EXPECT_EQ(order[1].kind, K::kFault);
  EXPECT_EQ(order[1].event_id, 1u);
  EXPECT_EQ(order[2].kind, K::kGain);
  EXPECT_EQ(order[2].event_id, 0u);
  EXPECT_EQ(order[3].kind, K::kWind);
  EXPECT_EQ(order[3].event_id, 0u);
  EXPECT_EQ(order[4].kind, K::kManifest);

  const Manifest m = manifest_of(s, 1234);
  EXPECT_EQ(m.injector_id, 1234u);
  EXPECT_EQ(m.name, "mixed");
  EXPECT_EQ(m.seed, 42u);
  EXPECT_EQ(m.fault_events, 2u);
  EXPECT_EQ(m.gain_events, 1u);
  EXPECT_EQ(m.wind_events, 1u);
}

TEST(Publication, AnEmptyScenarioIsItsManifestAlone) {
  scenario::Scenario s;
  s.name = "quiet";
  const auto order = publication_order(s);
  ASSERT_EQ(order.size(), 1u);
  EXPECT_EQ(order[0].kind, Item::Kind::kManifest);
  const Manifest m = manifest_of(s, 1);
  EXPECT_EQ(m.fault_events + m.gain_events + m.wind_events, 0u);
  EXPECT_NO_THROW(check_publishable(s));
}

TEST(Publication, EachItemIsDescribedByWhatItCarries) {
  const scenario::Scenario s = two_faults_a_gain_and_a_wind();
  EXPECT_EQ(describe(s, {Item::Kind::kFault, 0}),
            "fault event 0 (vehicle 7: abrupt on rotor 3, severity 0.40, at t=10.000s)");
  EXPECT_EQ(describe(s, {Item::Kind::kFault, 1}),
            "fault event 1 (vehicle 8: failure on rotor 2, severity 0.40, at t=20.000s for 1.500s)");
  EXPECT_EQ(describe(s, {Item::Kind::kGain, 0}), "gain switch 0 (vehicle 7: gains 'soft' at t=5.000s)");
  EXPECT_EQ(describe(s, {Item::Kind::kWind, 0}), "wind change 0 (vehicle 8: 4.0 m/s at t=2.000s)");
  EXPECT_EQ(describe(s, {Item::Kind::kManifest, 0}),
            "the manifest of scenario 'mixed' (2 fault(s), 1 gain switch(es), 1 wind change(s))");
}

TEST(Publication, AGainSwitchWithoutItsFileTextIsRefusedByName) {
  scenario::Scenario s = two_faults_a_gain_and_a_wind();
  EXPECT_NO_THROW(check_publishable(s));
  s.gains.push_back({9, 1.0, "lost", ""});
  try {
    check_publishable(s);
    ADD_FAILURE() << "published a gain switch with no gains to send";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "gain switch 1 (vehicle 9, 'lost'): no gains file text to send");
  }
}

}  // namespace
}  // namespace rotorguard::fault_injector
