// Survival counted on hand-made flights: every figure worked out by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "evaluate/survival.hpp"

namespace rotorguard::evaluate {
namespace {

SurvivalFlight flight(std::uint32_t id, int condition, double severity, int reaction, bool crashed) {
  SurvivalFlight f;
  f.flight = id;
  f.condition = condition;
  f.rotor = condition ? 2 : 0;
  f.severity = condition ? severity : 0.0;
  f.onset_s = condition ? 20.0 : kUndefined;
  f.reaction = reaction;
  f.crashed = crashed;
  f.hover_mission = true;
  return f;
}

TEST(Survival, CountsEachSideAndTimesFromTheOnset) {
  std::vector<SurvivalFlight> v;
  // With the reaction (ids 1-5): three failures, two land, one crashes; an
  // abrupt 0.5 survives; a nominal flight reacted to by a false alarm, kept.
  for (std::uint32_t i = 1; i <= 3; ++i) {
    SurvivalFlight f = flight(i, 5, 1.0, 1, i == 3);
    f.alarm_s = 20.0 + 0.01 * i;   // 0.01, 0.02, 0.03 s after the onset
    f.reaction_s = 20.1 + 0.01 * i;  // 0.11, 0.12, 0.13 s
    f.altitude_lost = 0.3 + 0.2 * i;  // 0.5, 0.7, 0.9 m
    if (i < 3) {
      f.touchdown_s = 30.0 + i;  // 11 and 12 s
      f.landed = true;
    }
    v.push_back(f);
  }
  SurvivalFlight a = flight(4, 2, 0.5, 1, false);
  a.reaction_s = 20.2;
  v.push_back(a);
  SurvivalFlight n = flight(5, 0, 0, 1, false);
  n.reaction_s = 12.0;
  v.push_back(n);
  // Their twins without (ids 6-10, twin_of 1-5): every failure crashes, the abrupt too.
  for (std::uint32_t i = 1; i <= 5; ++i) {
    SurvivalFlight t = v[i - 1];
    t.flight = i + 5;
    t.twin_of = i;
    t.reaction = 0;
    t.crashed = i <= 4;
    t.landed = false;
    t.alarm_s = t.reaction_s = t.touchdown_s = kUndefined;
    v.push_back(t);
  }
  // A flight that says nothing about a reaction is not counted; nor one that
  // crashed before its fault began.
  v.push_back(flight(99, 5, 1.0, -1, true));
  SurvivalFlight early = flight(98, 5, 1.0, 1, true);
  early.end_s = 12.0;  // onset 20 s
  v.push_back(early);

  const SurvivalMetrics m = compute_survival(v);
  EXPECT_TRUE(m.paired);
  EXPECT_EQ(m.by_condition[1][5].flights, 3u);
  EXPECT_EQ(m.ended_before_onset[1], 1u);
  EXPECT_EQ(m.ended_before_onset[0], 0u);
  EXPECT_EQ(m.by_condition[1][5].crashed, 1u);
  EXPECT_EQ(m.by_condition[1][5].landed, 2u);
  EXPECT_NEAR(m.by_condition[1][5].survival(), 2.0 / 3.0, 1e-12);
  EXPECT_EQ(m.by_condition[0][5].crashed, 3u);
  EXPECT_EQ(m.by_condition[0][5].survival(), 0.0);
  EXPECT_EQ(m.failure_in_hover[1].flights, 3u);
  EXPECT_EQ(m.abrupt_from_30[1].flights, 1u);
  EXPECT_EQ(m.abrupt_from_30[1].crashed, 0u);
  EXPECT_EQ(m.abrupt_from_30[0].crashed, 1u);
  EXPECT_EQ(m.by_severity[1][2][severity_bin(0.5)].flights, 1u);
  // Nearest rank: the median of three is the second, the p95 the third.
  EXPECT_NEAR(m.to_alarm[5].median, 0.02, 1e-9);
  EXPECT_NEAR(m.to_alarm[5].p95, 0.03, 1e-9);
  EXPECT_NEAR(m.to_reaction[5].median, 0.12, 1e-9);
  EXPECT_EQ(m.to_touchdown[5].n, 2u);
  EXPECT_NEAR(m.to_touchdown[5].median, 11.0, 1e-9);
  EXPECT_NEAR(m.to_touchdown[5].p95, 12.0, 1e-9);
  EXPECT_NEAR(m.to_reaction[2].median, 0.2, 1e-9);
  EXPECT_EQ(m.altitude_lost[5].n, 3u);
  EXPECT_NEAR(m.altitude_lost[5].median, 0.7, 1e-9);
  EXPECT_NEAR(m.altitude_lost[5].max, 0.9, 1e-9);
  EXPECT_EQ(m.altitude_lost[2].n, 0u);
  EXPECT_EQ(m.nominal, 1u);
  EXPECT_EQ(m.nominal_reacted, 1u);
  EXPECT_EQ(m.nominal_crashed, 0u);
  // Twins: flights 1, 2 and 4 survived where theirs crashed; none the other way.
  EXPECT_EQ(m.saved, 3u);
  EXPECT_EQ(m.lost, 0u);
  const std::string text = survival_text(m);
  EXPECT_NE(text.find("66.7% (2/3) | 0.0% (0/3)"), std::string::npos) << text;
  EXPECT_NE(survival_html(m).find("Survival with the fault reaction"), std::string::npos);
}

TEST(Survival, ARecordingWithoutReactionsIsRefused) {
  EXPECT_THROW(compute_survival({flight(1, 5, 1.0, -1, true)}), std::invalid_argument);
}

}  // namespace
}  // namespace rotorguard::evaluate
