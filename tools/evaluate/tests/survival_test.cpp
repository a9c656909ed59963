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
  // A pair that differs although the reacting one never reacted: apart.
  SurvivalFlight quiet = flight(20, 0, 0, 1, true);
  v.push_back(quiet);
  SurvivalFlight quiet_twin = quiet;
  quiet_twin.flight = 21, quiet_twin.twin_of = 20, quiet_twin.reaction = 0, quiet_twin.crashed = false;
  v.push_back(quiet_twin);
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
  EXPECT_EQ(m.nominal, 2u);
  EXPECT_EQ(m.nominal_reacted, 1u);
  EXPECT_EQ(m.nominal_crashed, 1u);
  // Twins: flights 1, 2 and 4 survived where theirs crashed; none the other
  // way; flight 20 crashed and its twin did not, with no reaction.
  EXPECT_EQ(m.saved, 3u);
  EXPECT_EQ(m.lost, 0u);
  EXPECT_EQ(m.differ_unreacted, 1u);
  EXPECT_NE(survival_text(m).find("0 lost by it; 1 differ with no reaction"), std::string::npos) << survival_text(m);
  const std::string text = survival_text(m);
  EXPECT_NE(text.find("66.7% (2/3) | 0.0% (0/3)"), std::string::npos) << text;
  EXPECT_NE(survival_html(m).find("Survival with the fault reaction"), std::string::npos);
}

// Complete failures by the three other rotors' thrust over the weight: the
// bins' edges, a hover mission apart, a flight without a recorded vehicle
// left out of the bins (not of the survival).
TEST(Survival, FailuresByThreeRotorThrustOverWeight) {
  std::vector<SurvivalFlight> v;
  const double margins[] = {1.05, 1.1, 1.19, 1.2, 1.25, 1.3, 1.4, kUndefined};
  const bool crashed[] = {true, true, true, false, true, false, false, true};
  for (std::uint32_t i = 0; i < 8; ++i) {
    SurvivalFlight f = flight(i + 1, 5, 1.0, 1, crashed[i]);
    f.three_rotor_margin = margins[i];
    f.hover_mission = i % 2 == 0;  // 1.05, 1.19, 1.25, 1.4 (and the unknown)
    v.push_back(f);
  }
  const SurvivalMetrics m = compute_survival(v);
  EXPECT_EQ(margin_bin(1.0999), 0);
  EXPECT_EQ(margin_bin(1.1), 1);
  EXPECT_EQ(margin_bin(1.3), 3);
  EXPECT_EQ(margin_bin(kUndefined), -1);
  const auto& with = m.failure_by_margin[1];
  EXPECT_EQ(with[0].flights, 1u);  // 1.05
  EXPECT_EQ(with[0].crashed, 1u);
  EXPECT_EQ(with[1].flights, 2u);  // 1.1, 1.19
  EXPECT_EQ(with[1].crashed, 2u);
  EXPECT_EQ(with[2].flights, 2u);  // 1.2 survives, 1.25 crashes
  EXPECT_EQ(with[2].crashed, 1u);
  EXPECT_EQ(with[3].flights, 2u);  // 1.3, 1.4
  EXPECT_EQ(with[3].crashed, 0u);
  EXPECT_EQ(m.failure_in_hover_by_margin[1][1].flights, 1u);  // 1.19
  EXPECT_EQ(m.failure_in_hover_by_margin[1][2].flights, 1u);  // 1.25
  EXPECT_EQ(m.failure_in_hover_by_margin[1][2].crashed, 1u);
  EXPECT_EQ(m.failure_in_hover_by_margin[1][3].flights, 1u);  // 1.4
  EXPECT_EQ(m.by_condition[1][5].flights, 8u);  // the unknown margin counts in survival
  EXPECT_EQ(m.failure_by_margin[0][3].flights, 0u);  // nothing without the reaction
  const std::string text = survival_text(m);
  EXPECT_NE(text.find("thrust / weight 1.20-1.30: 50.0% (1/2); in a hover mission 0.0% (0/1)"), std::string::npos)
      << text;
  const std::string html = survival_html(m);
  EXPECT_NE(html.find("<td>&lt; 1.10</td>"), std::string::npos);
  EXPECT_EQ(html.find("<td>< 1.10"), std::string::npos);
  EXPECT_NE(html.find("<td>&ge; 1.30</td>"), std::string::npos);
}

TEST(Survival, ARecordingWithoutReactionsIsRefused) {
  EXPECT_THROW(compute_survival({flight(1, 5, 1.0, -1, true)}), std::invalid_argument);
}

}  // namespace
}  // namespace rotorguard::evaluate
