// Which reaction a detection's debounced alarm asks for, and the packing
// that hands an alarm from a DDS listener to the control thread.
#include "control/reaction.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace rotorguard::control {
namespace {

AlarmSummary alarm(int condition, int rotor) {
  AlarmSummary a;
  a.state = AlarmSummary::State::kAlarm;
  a.condition = condition;
  a.rotor = rotor;
  a.rotor_effectiveness.fill(std::nanf(""));
  return a;
}

TEST(Reaction, EachConditionItsMode) {
  const Reaction none;
  EXPECT_EQ(reaction_for(alarm(5, 3), none, NAN).mode, ReactionMode::kRotorLost);
  EXPECT_EQ(reaction_for(alarm(5, 3), none, NAN).rotor, 3);
  EXPECT_EQ(reaction_for(alarm(3, 1), none, NAN).mode, ReactionMode::kGentle);
  for (int c : {1, 2, 4}) EXPECT_EQ(reaction_for(alarm(c, 2), none, NAN).mode, ReactionMode::kReallocate) << c;
  EXPECT_TRUE(reaction_for(alarm(5, 3), none, NAN).lands());
  EXPECT_FALSE(reaction_for(alarm(2, 3), none, NAN).lands());
}

TEST(Reaction, TheEffectivenessIsTheDetectionsThenTheControllersThenThePrior) {
  AlarmSummary a = alarm(2, 4);
  EXPECT_DOUBLE_EQ(reaction_for(a, {}, NAN).effectiveness, 0.5);  // abrupt's prior
  EXPECT_DOUBLE_EQ(reaction_for(a, {}, 0.35).effectiveness, 0.35);
  a.rotor_effectiveness[3] = 0.25f;
  EXPECT_DOUBLE_EQ(reaction_for(a, {}, 0.35).effectiveness, 0.25);
  a.rotor_effectiveness[3] = 0.0f;  // never taken for lost: that is the failure alarm's
  EXPECT_DOUBLE_EQ(reaction_for(a, {}, NAN).effectiveness, 0.15);
}

TEST(Reaction, NoNewsKeepsTheReactionAndAReleaseEndsARealloction) {
  const Reaction weak = reaction_for(alarm(2, 2), {}, NAN);
  AlarmSummary warming;
  warming.state = AlarmSummary::State::kWarmingUp;
  EXPECT_EQ(reaction_for(warming, weak, NAN), weak);
  AlarmSummary grounded;
  grounded.state = AlarmSummary::State::kGrounded;
  EXPECT_EQ(reaction_for(grounded, weak, NAN), weak);
  EXPECT_EQ(reaction_for(alarm(5, 0), weak, NAN), weak);  // a 6-condition model names no rotor
  AlarmSummary nominal;
  nominal.state = AlarmSummary::State::kNominal;
  EXPECT_EQ(reaction_for(nominal, weak, NAN).mode, ReactionMode::kNone);
  // About the same estimate again: no change; a failure alarm escalates.
  AlarmSummary again = alarm(2, 2);
  again.rotor_effectiveness[1] = 0.55f;
  EXPECT_EQ(reaction_for(again, weak, NAN), weak);
  EXPECT_EQ(reaction_for(alarm(5, 2), weak, NAN).mode, ReactionMode::kRotorLost);
}

// Spinning on three rotors the detector sees what it never saw: a lost
// rotor's reaction holds to touchdown whatever it says; a damaged
// propeller's descent is not stopped by a weaker alarm or a release, but a
// failure escalates it.
TEST(Reaction, AReactionThatLandsHoldsToTouchdown) {
  const Reaction lost = reaction_for(alarm(5, 2), {}, NAN);
  AlarmSummary nominal;
  nominal.state = AlarmSummary::State::kNominal;
  for (const AlarmSummary& a : {nominal, alarm(4, 2), alarm(1, 3), alarm(3, 1)}) EXPECT_EQ(reaction_for(a, lost, NAN), lost);
  const Reaction gentle = reaction_for(alarm(3, 1), {}, NAN);
  EXPECT_EQ(reaction_for(nominal, gentle, NAN), gentle);
  EXPECT_EQ(reaction_for(alarm(2, 1), gentle, NAN), gentle);
  EXPECT_EQ(reaction_for(alarm(5, 1), gentle, NAN).mode, ReactionMode::kRotorLost);
}

TEST(Reaction, AnAlarmPacksIntoOneWordAndBack) {
  AlarmSummary a = alarm(4, 3);
  a.rotor_effectiveness = {1.0f, 0.5f, 0.25f, std::nanf("")};
  const std::uint64_t w = pack(a);
  EXPECT_NE(w, 0u);
  const AlarmSummary b = unpack(w);
  EXPECT_EQ(b.state, a.state);
  EXPECT_EQ(b.condition, 4);
  EXPECT_EQ(b.rotor, 3);
  EXPECT_NEAR(b.rotor_effectiveness[1], 0.5f, 1e-3);
  EXPECT_NEAR(b.rotor_effectiveness[2], 0.25f, 1e-3);
  EXPECT_TRUE(std::isnan(b.rotor_effectiveness[3]));
  EXPECT_EQ(unpack(0).state, AlarmSummary::State::kWarmingUp);  // none yet
}

}  // namespace
}  // namespace rotorguard::control
