// The fault reaction flown on the real plant core (CVODE, the rotor faults of
// dynamics/rotor_fault.hpp), in process and without DDS: the controller core
// gets the alarm a detection would bring, `delay` after the fault's onset,
// and the plant's touchdown judgement (its vehicle file's crash speed and
// tilt) says whether the vehicle survived. The same flights with the
// reaction off crash, as they do without rotorguard.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "controller/controller_core.hpp"
#include "plant/plant.hpp"

namespace rotorguard::controller {
namespace {

struct Outcome {
  bool crashed = false, landed = false;
  double impact_speed = 0.0;
  double max_spin = 0.0;       // largest |yaw rate| [rad/s]
  double altitude_lost = 0.0;  // from the onset to the lowest point before touchdown, or to the end [m]
  double reaction_at = -1.0;   // when the reaction came in [s]
  double final_altitude = 0.0;
  control::ReactionMode final_reaction = control::ReactionMode::kNone;
  int final_rotor = 0;               // the reaction's rotor at the end
  double final_effectiveness = 1.0;  // the reaction's rotor effectiveness at the end
  double own_estimate = 0.0;         // the controller's own, of the faulty rotor, at the end (NaN: none)
  std::string detail;
};

class Flight : public plant::PlantOutput {
 public:
  void on_imu(std::uint32_t, std::uint64_t, std::uint64_t, const dynamics::ImuReading&,
              const dynamics::FaultLabel&) override {}
  void on_state(std::uint32_t, std::uint64_t, const dynamics::RigidBodyState& s) override { state = s; }
  void on_event(std::uint32_t, std::uint64_t stamp_ns, plant::EventKind kind, double impact,
                const std::string& detail) override {
    if (kind == plant::EventKind::kCrashed) out.crashed = true, out.impact_speed = impact, out.detail = detail;
    if (kind == plant::EventKind::kLanded && stamp_ns > 1'000'000'000ull) out.landed = true, out.impact_speed = impact;
  }
  dynamics::RigidBodyState state;
  Outcome out;
};

// Hover at `altitude`, the fault at its onset; with `alarm` the controller
// gets it (a detection's debounced alarm) `delay` after the onset, and with
// `release` a nominal detection `release` seconds after that. `healthy`: the
// fault is not flown (a false alarm).
Outcome fly(const dynamics::RotorFault& fault, std::optional<control::AlarmSummary> alarm, double altitude = 10.0,
            double delay = 0.03, double duration = 40.0, bool healthy = false, double release = -1.0,
            const dynamics::VehicleParams& vehicle = dynamics::VehicleParams::iris(), double payload_kg = 0.0,
            const dynamics::WindParams& wind = {}) {
  plant::PlantConfig pc;
  pc.duration_s = duration;
  plant::VehicleSpec v;
  v.id = 1;
  v.params = vehicle;
  v.params.mass += payload_kg;  // the plant carries it; the controller knows the bare vehicle
  v.wind = wind;
  if (!healthy) v.faults.push_back(fault);
  pc.vehicles.push_back(v);
  Flight f;
  plant::Plant plant(pc, f);
  ControllerConfig cc;
  cc.fault_reaction = alarm.has_value();
  cc.vehicle = vehicle;
  cc.default_mission.altitude_m = altitude;
  ControllerCore core(cc);
  plant.start();
  double lowest = 1e9, onset_z = 0.0;
  bool alarmed = false, released = false;
  while (!plant.duration_elapsed() && plant.flying(0)) {
    const double t = double(plant.now_ns()) * 1e-9;
    StepEvents ev;
    if (alarm && !alarmed && t >= fault.onset_s + delay) {
      core.alarm(1, *alarm);
      alarmed = true;
      f.out.reaction_at = t;
    }
    if (alarmed && release >= 0 && !released && t >= f.out.reaction_at + release) {
      control::AlarmSummary nominal;
      nominal.state = control::AlarmSummary::State::kNominal;
      core.alarm(1, nominal);
      released = true;
    }
    const auto u = core.step(1, plant.now_ns(), f.state, ev);
    if (u) plant.set_command(0, *u);
    plant.step();
    if (t >= fault.onset_s) {
      if (onset_z == 0.0) onset_z = f.state.position.z();
      if (!f.out.landed && !f.out.crashed) lowest = std::min(lowest, -f.state.position.z());
      f.out.max_spin = std::max(f.out.max_spin, std::abs(f.state.angular_velocity.z()));
    }
    if (f.out.landed || f.out.crashed) break;
  }
  f.out.altitude_lost = -onset_z - std::max(lowest, 0.0);
  f.out.final_altitude = -f.state.position.z();
  f.out.final_reaction = core.reaction_of(1).value_or(control::Reaction{}).mode;
  f.out.final_effectiveness = core.reaction_of(1).value_or(control::Reaction{}).effectiveness;
  f.out.final_rotor = core.reaction_of(1).value_or(control::Reaction{}).rotor;
  f.out.own_estimate = core.own_estimate(1, fault.rotor).value_or(std::nan(""));
  return f.out;
}

dynamics::VehicleParams shipped_vehicle(const std::string& name) {
  return dynamics::load_vehicle(std::string(ROTORGUARD_SOURCE_DIR) + "/config/vehicles/" + name + ".yaml");
}

dynamics::RotorFault fault_of(dynamics::FaultCondition c, int rotor, double severity, double onset = 12.0) {
  dynamics::RotorFault f;
  f.condition = c;
  f.rotor = rotor;
  f.severity = severity;
  f.onset_s = onset;
  return f;
}

control::AlarmSummary alarm_of(int condition, int rotor) {
  control::AlarmSummary a;
  a.state = control::AlarmSummary::State::kAlarm;
  a.condition = condition;
  a.rotor = rotor;
  a.rotor_effectiveness.fill(std::nanf(""));
  return a;
}

std::string describe(const Outcome& o) {
  char text[200];
  std::snprintf(text, sizeof text, "crashed %d landed %d impact %.2f m/s spin %.1f rad/s altitude lost %.1f m %s",
                o.crashed, o.landed, o.impact_speed, o.max_spin, o.altitude_lost, o.detail.c_str());
  return text;
}

// One rotor lost from hover at 5 and 10 m, on each rotor, the detection 15
// or 60 ms late: with the reaction the vehicle spins on three rotors and
// comes down at the land speed; without it, it crashes.
TEST(FaultReactionFlight, OneRotorLostFromHoverLandsWithTheReactionAndCrashesWithout) {
  for (double altitude : {5.0, 10.0}) {
    for (int rotor = 1; rotor <= 4; ++rotor) {
      const auto fault = fault_of(dynamics::FaultCondition::kFailure, rotor, 1.0);
      const Outcome off = fly(fault, std::nullopt, altitude);
      EXPECT_TRUE(off.crashed) << "rotor " << rotor << " from " << altitude << " m without: " << describe(off);
      for (double delay : {0.015, 0.06}) {
        const Outcome on = fly(fault, alarm_of(5, rotor), altitude, delay);
        EXPECT_TRUE(on.landed && !on.crashed)
            << "rotor " << rotor << " from " << altitude << " m, " << delay << " s late: " << describe(on);
        EXPECT_LT(on.impact_speed, 1.0) << describe(on);  // the 0.7 m/s land speed, not a fall
        EXPECT_GT(on.max_spin, 15.0) << describe(on);     // yaw given up: it spins
      }
    }
  }
}

// The demo's 0.58 kg quad (config/vehicles/quadx-0.58kg.yaml, its own
// vehicle file for the controller too): one rotor lost from hover at 6 m,
// each rotor, lands on three.
TEST(FaultReactionFlight, TheSmallAirframeLandsOnThreeRotorsToo) {
  const dynamics::VehicleParams vehicle =
      dynamics::load_vehicle(std::string(ROTORGUARD_SOURCE_DIR) + "/config/vehicles/quadx-0.58kg.yaml");
  for (int rotor = 1; rotor <= 4; ++rotor) {
    const Outcome on = fly(fault_of(dynamics::FaultCondition::kFailure, rotor, 1.0), alarm_of(5, rotor), 6.0, 0.03,
                           40.0, false, -1.0, vehicle);
    EXPECT_TRUE(on.landed && !on.crashed) << "rotor " << rotor << ": " << describe(on);
  }
}

// With a payload the controller does not know of (its integrators find it),
// from hover at 10 m, the detection 0.1 s late (the campaigns' median): with
// 0.25 kg three Iris rotors give 1.24 times the weight, and once the spin
// has built up the opposite rotor carries its share (up to 95%, as far as
// the spin balances it): every rotor lands. With 0.5 kg (1.08 times the
// weight) the pair spins the body up while it falls, and no controller on
// three rotors stops it in 10 m: it crashes, as it does without the reaction.
TEST(FaultReactionFlight, APayloadLandsOnThreeRotorsWhileTheirThrustAllows) {
  const auto iris = dynamics::VehicleParams::iris();
  for (int rotor = 1; rotor <= 4; ++rotor) {
    const auto fault = fault_of(dynamics::FaultCondition::kFailure, rotor, 1.0);
    const Outcome light = fly(fault, alarm_of(5, rotor), 10.0, 0.1, 40.0, false, -1.0, iris, 0.25);
    EXPECT_TRUE(light.landed && !light.crashed) << "rotor " << rotor << ", 0.25 kg: " << describe(light);
    // Rotors 1 and 3 (the front ones) still come down a little faster than
    // the 0.7 m/s asked (1.16 m/s) after the fall while the spin builds up.
    EXPECT_LT(light.impact_speed, 1.5) << describe(light);
    const Outcome heavy = fly(fault, alarm_of(5, rotor), 10.0, 0.1, 40.0, false, -1.0, iris, 0.5);
    EXPECT_TRUE(heavy.crashed) << "rotor " << rotor << ", 0.5 kg: " << describe(heavy);
  }
}

// Abrupt losses of 30-80% on each rotor: with the reaction (the mixer's
// estimate the condition's prior, 50%, whatever the real loss) none crashes;
// without it the strongest do.
TEST(FaultReactionFlight, AbruptLossesKeepFlyingWithTheReaction) {
  int crashed_off = 0;
  for (double severity : {0.3, 0.5, 0.6, 0.7, 0.8}) {
    for (int rotor = 1; rotor <= 4; ++rotor) {
      for (double delay : {0.015, 0.06}) {
        const auto fault = fault_of(dynamics::FaultCondition::kAbrupt, rotor, severity);
        const Outcome on = fly(fault, alarm_of(2, rotor), 5.0, delay, 30.0);
        EXPECT_FALSE(on.crashed) << severity << " on rotor " << rotor << ": " << describe(on);
        EXPECT_LT(on.altitude_lost, 1.0) << severity << " on rotor " << rotor << ": " << describe(on);
      }
      if (severity >= 0.7) {
        const Outcome off = fly(fault_of(dynamics::FaultCondition::kAbrupt, rotor, severity), std::nullopt, 5.0, 0.0, 30.0);
        crashed_off += off.crashed;
      }
    }
  }
  EXPECT_EQ(crashed_off, 8);  // every 70% and 80% loss, on every rotor, without the reaction
}

// The controller's own estimate of the weak rotor: the detection gives none
// (a model without per-rotor heads), so the re-allocation starts at the
// condition's prior (50% for abrupt) and follows the estimate, made from the
// rates and the thrusts asked since the alarm, to the real loss.
TEST(FaultReactionFlight, AReallocationFollowsTheControllersOwnEstimate) {
  for (double severity : {0.3, 0.5, 0.7}) {
    for (int rotor = 1; rotor <= 4; ++rotor) {
      const Outcome on = fly(fault_of(dynamics::FaultCondition::kAbrupt, rotor, severity), alarm_of(2, rotor), 5.0, 0.03,
                             17.0);
      ASSERT_FALSE(on.crashed) << describe(on);
      EXPECT_EQ(on.final_reaction, control::ReactionMode::kReallocate);
      EXPECT_NEAR(on.own_estimate, 1.0 - severity, 0.05) << severity << " on rotor " << rotor;
      EXPECT_NEAR(on.final_effectiveness, 1.0 - severity, 0.1) << severity << " on rotor " << rotor;
      std::printf("abrupt %.1f on rotor %d: own estimate %.3f, re-allocated at %.2f\n", severity, rotor,
                  on.own_estimate, on.final_effectiveness);
    }
  }
  // In wind and turbulence (6 m/s, W20 5 m/s), with 0.2 kg of payload the
  // controller does not know of: the gusts' torques are noise to it.
  dynamics::WindParams wind;
  wind.speed = 6.0;
  wind.direction = 1.0;
  wind.turbulence_w20 = 5.0;
  for (double severity : {0.3, 0.6}) {
    for (int rotor = 1; rotor <= 4; ++rotor) {
      const Outcome on = fly(fault_of(dynamics::FaultCondition::kAbrupt, rotor, severity), alarm_of(2, rotor), 5.0, 0.03,
                             17.0, false, -1.0, dynamics::VehicleParams::iris(), 0.2, wind);
      ASSERT_FALSE(on.crashed) << describe(on);
      EXPECT_NEAR(on.own_estimate, 1.0 - severity, 0.1) << severity << " on rotor " << rotor << " in turbulence";
      std::printf("abrupt %.1f on rotor %d in turbulence: own estimate %.3f, re-allocated at %.2f\n", severity, rotor,
                  on.own_estimate, on.final_effectiveness);
    }
  }
}

// A rotor that drops out now and then (loss of signal) has no steady share:
// its re-allocation keeps the condition's prior (80%) whatever the
// controller's estimate of its mean says, and the vehicle flies on.
TEST(FaultReactionFlight, ALossOfSignalKeepsThePrior) {
  for (int rotor = 1; rotor <= 4; ++rotor) {
    const Outcome on =
        fly(fault_of(dynamics::FaultCondition::kLossSignal, rotor, 0.6), alarm_of(4, rotor), 5.0, 0.03, 17.0);
    EXPECT_FALSE(on.crashed) << describe(on);
    EXPECT_EQ(on.final_reaction, control::ReactionMode::kReallocate);
    EXPECT_DOUBLE_EQ(on.final_effectiveness, 0.8) << "rotor " << rotor;
    EXPECT_TRUE(std::isfinite(on.own_estimate)) << "the estimate is made, not used";
  }
}

// A damaged propeller (destabilize): the gentler loops and a descent.
TEST(FaultReactionFlight, ADamagedPropellerComesDownGently) {
  for (int rotor = 1; rotor <= 4; ++rotor) {
    const Outcome on = fly(fault_of(dynamics::FaultCondition::kDestabilize, rotor, 1.0), alarm_of(3, rotor), 5.0);
    EXPECT_TRUE(on.landed && !on.crashed) << rotor << ": " << describe(on);
    EXPECT_EQ(on.final_reaction, control::ReactionMode::kGentle);
  }
}

// A false alarm: every mode entered on a healthy vehicle keeps it flying.
// The landing modes bring it down (the mission is lost, not the vehicle);
// a re-allocation released returns to normal and the hover goes on.
TEST(FaultReactionFlight, EveryModeOnAHealthyVehicleKeepsItFlying) {
  const auto none = fault_of(dynamics::FaultCondition::kFailure, 1, 1.0);
  for (int rotor = 1; rotor <= 4; ++rotor) {
    const Outcome lost = fly(none, alarm_of(5, rotor), 5.0, 0.03, 40.0, true);
    EXPECT_TRUE(lost.landed && !lost.crashed) << "rotor-lost mode, rotor " << rotor << ": " << describe(lost);
    const Outcome gentle = fly(none, alarm_of(3, rotor), 5.0, 0.03, 40.0, true);
    EXPECT_TRUE(gentle.landed && !gentle.crashed) << "gentle mode, rotor " << rotor << ": " << describe(gentle);
    const Outcome weak = fly(none, alarm_of(2, rotor), 5.0, 0.03, 25.0, true, 3.0);
    EXPECT_FALSE(weak.crashed || weak.landed) << "re-allocation, rotor " << rotor << ": " << describe(weak);
    EXPECT_EQ(weak.final_reaction, control::ReactionMode::kNone);
    EXPECT_NEAR(weak.final_altitude, 5.0, 0.3) << describe(weak);
  }
}

// Other airframes than the Iris, the shipped vehicle files, from 5 and 10 m,
// the alarm 30 and 110 ms late: the 2.76 kg quad lands on whichever rotor it
// loses; the 4.5 kg heavy lift on either rear rotor. (Losing a front rotor it
// still crashes, at 3.3-4.3 m/s: its front arms are longer than its rear
// ones, so the two rotors left of the pair that spins it up pitch it toward
// the lost rotor, and its yaw inertia takes two seconds to spin it up while
// it tips.) Without the reaction every one crashes. And an abrupt 60% loss
// on each rotor keeps both flying.
TEST(FaultReactionFlight, OtherAirframesLandOnThreeRotors) {
  const auto quad = shipped_vehicle("quadx-2.76kg"), heavy = shipped_vehicle("heavy-lift-4.5kg");
  for (double altitude : {5.0, 10.0}) {
    for (int rotor = 1; rotor <= 4; ++rotor) {
      const auto fault = fault_of(dynamics::FaultCondition::kFailure, rotor, 1.0);
      for (const auto* v : {&quad, &heavy}) {
        const Outcome off = fly(fault, std::nullopt, altitude, 0.0, 40.0, false, -1.0, *v);
        EXPECT_TRUE(off.crashed) << v->name << " rotor " << rotor << " from " << altitude << " m without: " << describe(off);
      }
      for (double delay : {0.03, 0.11}) {
        const Outcome q = fly(fault, alarm_of(5, rotor), altitude, delay, 40.0, false, -1.0, quad);
        EXPECT_TRUE(q.landed && !q.crashed)
            << "2.76 kg, rotor " << rotor << " from " << altitude << " m, " << delay << " s late: " << describe(q);
        EXPECT_LT(q.impact_speed, 1.5) << describe(q);
        if (altitude == 10.0 && delay == 0.11) {
          // An abrupt 60% loss: re-allocated, both go on flying.
          const auto abrupt = fault_of(dynamics::FaultCondition::kAbrupt, rotor, 0.6);
          for (const auto* v : {&quad, &heavy}) {
            const Outcome a = fly(abrupt, alarm_of(2, rotor), altitude, delay, 40.0, false, -1.0, *v);
            EXPECT_FALSE(a.crashed || a.landed) << v->name << " abrupt 60% on rotor " << rotor << ": " << describe(a);
            EXPECT_LT(a.altitude_lost, 2.0) << v->name << " abrupt 60% on rotor " << rotor << ": " << describe(a);
          }
        }
        if (rotor == 2 || rotor == 4) {
          const Outcome h = fly(fault, alarm_of(5, rotor), altitude, delay, 40.0, false, -1.0, heavy);
          EXPECT_TRUE(h.landed && !h.crashed)
              << "4.5 kg, rotor " << rotor << " from " << altitude << " m, " << delay << " s late: " << describe(h);
          EXPECT_LT(h.impact_speed, 1.5) << describe(h);
        }
      }
    }
  }
}

// A failure alarm that names the wrong rotor (the detector calling the rotor
// beside the lost one) is taken for the one the controller itself finds
// lost: it lands. 110 ms after the onset (a 100 ms hold) the controller's
// recent fit tells at the alarm; 35 ms after it (failure's 30 ms hold) the
// fit is half from before the onset, and the lost rotor is found once the
// fit has 100 ms from after the alarm. The right rotor named keeps its
// rotor, and on a healthy vehicle a failure alarm keeps its rotor.
TEST(FaultReactionFlight, AFailureAlarmNamingTheWrongRotorIsTakenForTheLostOne) {
  const int beside[] = {0, 3, 4, 1, 2};  // left for right: 1 <-> 3, 2 <-> 4
  for (const double delay : {0.035, 0.11}) {
    for (int rotor = 1; rotor <= 4; ++rotor) {
      const auto fault = fault_of(dynamics::FaultCondition::kFailure, rotor, 1.0);
      const Outcome o = fly(fault, alarm_of(5, beside[rotor]), 10.0, delay);
      EXPECT_EQ(o.final_rotor, rotor) << "rotor " << rotor << " lost, rotor " << beside[rotor] << " named, " << delay;
      EXPECT_TRUE(o.landed && !o.crashed) << "rotor " << rotor << " lost, rotor " << beside[rotor] << " named, "
                                          << delay << " s: " << describe(o);
      const Outcome right = fly(fault, alarm_of(5, rotor), 10.0, delay);
      EXPECT_EQ(right.final_rotor, rotor) << "rotor " << rotor << " lost and named, " << delay;
      EXPECT_TRUE(right.landed && !right.crashed) << describe(right);
      const Outcome healthy = fly(fault, alarm_of(5, beside[rotor]), 10.0, delay, 40.0, true);
      EXPECT_EQ(healthy.final_rotor, beside[rotor]) << "a false alarm on rotor " << beside[rotor] << ", " << delay;
      EXPECT_TRUE(healthy.landed && !healthy.crashed) << describe(healthy);
    }
  }
}

}  // namespace
}  // namespace rotorguard::controller
