// The controller's core driven with plain structs, no DDS: where a mission
// starts, when a gain switch acts, what a finished vehicle gets, and that a
// known vehicle's step allocates nothing.
#include <gtest/gtest.h>

#include <cmath>

#include "allocation_counter.hpp"
#include "controller/controller_core.hpp"

namespace rotorguard::controller {
namespace {

using dynamics::Phase;
using dynamics::RigidBodyState;

constexpr std::uint64_t kStep = 4'000'000;  // 250 Hz [ns]

RigidBodyState at(double n, double e, double z, Phase phase = Phase::kLanded) {
  RigidBodyState s;
  s.position = {n, e, z};
  s.phase = phase;
  return s;
}

ControllerConfig waypoint_config(bool relative) {
  ControllerConfig c;
  c.default_mission.type = control::MissionType::kWaypoints;
  c.default_mission.altitude_m = 3.0;
  control::Waypoint w;
  w.position = {10.0, 0.0, -3.0};
  c.default_mission.waypoints = {w};
  c.waypoints_relative_to_start = relative;
  return c;
}

TEST(ControllerCore, AWaypointMissionStartsWhereEachVehicleDoes) {
  ControllerCore core(waypoint_config(true));
  StepEvents ev;
  ASSERT_TRUE(core.step(7, 0, at(100.0, -50.0, 0.0), ev));
  EXPECT_TRUE(ev.new_vehicle);
  ASSERT_TRUE(ev.waypoint.has_value()) << "the first target is a change from none";
  EXPECT_EQ(*ev.waypoint, 0u);
  const auto m = core.mission_of(7);
  ASSERT_TRUE(m);
  ASSERT_EQ(m->targets.size(), 2u);
  EXPECT_DOUBLE_EQ(m->targets[0].position.x(), 100.0);  // the take-off point, 3 m above the start
  EXPECT_DOUBLE_EQ(m->targets[0].position.z(), -3.0);
  EXPECT_DOUBLE_EQ(m->targets[1].position.x(), 110.0);  // the waypoint, shifted by the start
  EXPECT_DOUBLE_EQ(m->targets[1].position.y(), -50.0);
  core.step(7, kStep, at(100.0, -50.0, 0.0), ev);
  EXPECT_FALSE(ev.new_vehicle);
  EXPECT_FALSE(ev.waypoint) << "same target: no setpoint event";

  ControllerCore absolute(waypoint_config(false));
  absolute.step(7, 0, at(100.0, -50.0, 0.0), ev);
  EXPECT_DOUBLE_EQ(absolute.mission_of(7)->targets[1].position.x(), 10.0);
  EXPECT_DOUBLE_EQ(absolute.mission_of(7)->targets[1].position.y(), 0.0);
}

TEST(ControllerCore, AVehicleTakenOverInTheAirCountsAltitudeFromTheGround) {
  ControllerConfig c;  // hover 5 m above the ground
  ControllerCore core(c);
  StepEvents ev;
  // Seen at stamp 0 in the air (a campaign's start altitude): 5 m above it.
  core.step(1, 0, at(0, 0, -10.0, Phase::kAirborne), ev);
  EXPECT_DOUBLE_EQ(core.mission_of(1)->targets[0].position.z(), -15.0);
  // Seen later in the air (a controller that took over): 5 m above the ground.
  core.step(2, 2'000'000'000, at(0, 0, -10.0, Phase::kAirborne), ev);
  EXPECT_DOUBLE_EQ(core.mission_of(2)->targets[0].position.z(), -5.0);
  EXPECT_EQ(core.mission_of(2)->t0_ns, 2'000'000'000u);
  EXPECT_FALSE(core.mission_of(3));
}

TEST(ControllerCore, AGainSwitchActsAtTheFirstStateAtOrAfterItsTimeAlsoWhenItCameFirst) {
  ControllerConfig c;
  control::ControllerGains soft = c.gains;
  soft.name = "soft";
  soft.roll_p *= 0.5;
  soft.vertical_position_p *= 0.25;
  ControllerCore core(c);
  core.schedule_gains(3, 10 * kStep, soft);  // before vehicle 3 is seen

  // The same vehicle flown by hand: the original gains, switched at step 10.
  const dynamics::VehicleParams model = c.vehicle;
  control::CascadedController reference(model, c.gains);
  control::MissionPlanner planner(c.default_mission, {0, 0, 0}, 0.0, 0.0);
  StepEvents ev;
  for (int k = 0; k < 20; ++k) {
    const std::uint64_t stamp = static_cast<std::uint64_t>(k) * kStep;
    RigidBodyState s = at(0.0, 0.0, -0.01 * k, k == 0 ? Phase::kLanded : Phase::kAirborne);
    s.velocity = {0.1, 0.0, -0.2};
    const auto u = core.step(3, stamp, s, ev);
    if (k == 10) reference.set_gains(soft);
    const dynamics::MotorCommands want =
        reference.update(s, planner.setpoint(static_cast<double>(stamp) * 1e-9), k == 0 ? 1.0 / 250.0 : 0.004);
    ASSERT_TRUE(u);
    for (int r = 0; r < 4; ++r) EXPECT_DOUBLE_EQ((*u)[r], want[r]) << "step " << k << " rotor " << r;
    if (k == 10) {
      ASSERT_NE(ev.switched, nullptr);
      EXPECT_EQ(ev.switched->name, "soft");
    } else {
      EXPECT_EQ(ev.switched, nullptr) << "step " << k;
    }
  }
  // A switch for a known vehicle, due at once; two due together: the later time's gains win.
  control::ControllerGains a = soft, b = soft;
  a.name = "a";
  b.name = "b";
  core.schedule_gains(3, 21 * kStep, b);
  core.schedule_gains(3, 20 * kStep, a);
  core.step(3, 21 * kStep, at(0, 0, -1, Phase::kAirborne), ev);
  ASSERT_NE(ev.switched, nullptr);
  EXPECT_EQ(ev.switched->name, "b");
}

TEST(ControllerCore, AFinishedOrCrashedVehicleGetsNoCommandsAndIsCountedOnce) {
  ControllerCore core(ControllerConfig{});
  StepEvents ev;
  EXPECT_TRUE(core.step(1, 0, at(0, 0, 0), ev));
  EXPECT_TRUE(core.step(2, 0, at(5, 0, 0), ev));
  EXPECT_FALSE(core.step(1, kStep, at(0, 0, 0, Phase::kCrashed), ev));
  EXPECT_FALSE(core.step(1, 2 * kStep, at(0, 0, 0, Phase::kCrashed), ev));
  EXPECT_FALSE(core.step(1, 3 * kStep, at(0, 0, 0, Phase::kLanded), ev)) << "done stays done";
  EXPECT_FALSE(core.step(2, kStep, at(5, 0, 0, Phase::kFinished), ev));
  EXPECT_FALSE(core.step(9, 0, at(0, 0, 0, Phase::kFinished), ev)) << "an unknown vehicle that has finished";
  EXPECT_FALSE(core.mission_of(9)) << "is not made";
  EXPECT_EQ(core.stats().vehicles, 2u);
  EXPECT_EQ(core.stats().finished, 2u);
  EXPECT_EQ(core.stats().states, 2u);
}

TEST(ControllerCore, AKnownVehiclesStepAllocatesNothing) {
  if (!ROTORGUARD_COUNT_ALLOCATIONS) GTEST_SKIP() << "sanitizer build";
  ControllerCore core(waypoint_config(true));
  StepEvents ev;
  core.step(1, 0, at(0, 0, 0), ev);  // first sight allocates its vehicle
  control::ControllerGains g;
  g.name = "later";
  core.schedule_gains(1, 500 * kStep, g);
  const long allocations = testing::allocations_in([&] {
    for (int k = 1; k < 2000; ++k) {
      const auto u = core.step(1, static_cast<std::uint64_t>(k) * kStep, at(0.001 * k, 0, -0.002 * k, Phase::kAirborne), ev);
      if (!u) break;
    }
  });
  EXPECT_EQ(allocations, 0) << "a step allocated";
  EXPECT_EQ(core.stats().states, 2000u);
}

control::AlarmSummary alarm(int condition, int rotor) {
  control::AlarmSummary a;
  a.state = control::AlarmSummary::State::kAlarm;
  a.condition = condition;
  a.rotor = rotor;
  a.rotor_effectiveness.fill(std::nanf(""));
  return a;
}

// The reaction follows the alarms only with fault_reaction on, acts from the
// next step, is said once in the step's events, and a released alarm
// returns a re-allocation to normal.
TEST(ControllerCore, AnAlarmSwitchesTheReactionAtTheNextStepOnlyWhenReactionIsOn) {
  for (const bool on : {false, true}) {
    ControllerConfig cfg;
    cfg.fault_reaction = on;
    ControllerCore core(cfg);
    StepEvents ev;
    core.step(1, 0, at(0, 0, -5, Phase::kAirborne), ev);
    core.alarm(1, alarm(2, 2));
    core.alarm(7, alarm(2, 2));  // an unknown vehicle: dropped
    EXPECT_EQ(core.reaction_of(1)->mode, control::ReactionMode::kNone);  // not before its next step
    core.step(1, kStep, at(0, 0, -5, Phase::kAirborne), ev);
    EXPECT_EQ(core.reaction_of(1)->mode, on ? control::ReactionMode::kReallocate : control::ReactionMode::kNone);
    EXPECT_EQ(ev.reaction.has_value(), on);
    EXPECT_FALSE(core.reaction_of(7).has_value());
    if (!on) continue;
    EXPECT_EQ(ev.reaction->rotor, 2);
    core.step(1, 2 * kStep, at(0, 0, -5, Phase::kAirborne), ev);
    EXPECT_FALSE(ev.reaction.has_value());  // said once
    control::AlarmSummary nominal;
    nominal.state = control::AlarmSummary::State::kNominal;
    core.alarm(1, nominal);
    core.step(1, 3 * kStep, at(0, 0, -5, Phase::kAirborne), ev);
    ASSERT_TRUE(ev.reaction.has_value());
    EXPECT_EQ(ev.reaction->mode, control::ReactionMode::kNone);
    EXPECT_EQ(core.stats().reactions, 1u);
    EXPECT_EQ(core.stats().releases, 1u);
  }
}

// A vehicle in a reaction (three rotors, the least-squares mixer) steps
// without allocating either.
TEST(ControllerCore, AStepInAReactionAllocatesNothing) {
  if (!ROTORGUARD_COUNT_ALLOCATIONS) GTEST_SKIP() << "sanitizer build";
  ControllerConfig cfg;
  cfg.fault_reaction = true;
  ControllerCore core(cfg);
  StepEvents ev;
  core.step(1, 0, at(0, 0, -5, Phase::kAirborne), ev);
  core.alarm(1, alarm(5, 1));
  core.step(1, kStep, at(0, 0, -5, Phase::kAirborne), ev);  // the switch itself may allocate
  ASSERT_EQ(core.reaction_of(1)->mode, control::ReactionMode::kRotorLost);
  RigidBodyState spinning = at(0, 0, -5, Phase::kAirborne);
  spinning.angular_velocity = {0.3, -0.2, -25.0};
  const long allocations = testing::allocations_in([&] {
    for (int k = 2; k < 500; ++k) core.step(1, static_cast<std::uint64_t>(k) * kStep, spinning, ev);
  });
  EXPECT_EQ(allocations, 0) << "a step allocated";
}

}  // namespace
}  // namespace rotorguard::controller
