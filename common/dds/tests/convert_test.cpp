// The IDL conversions carry every field both ways: what the injector writes is
// the fault and wind the plant applies, what the plant writes is the state the
// controller flies on; simulation time survives to the nanosecond.
#include <gtest/gtest.h>

#include "dds/convert.hpp"

namespace rotorguard::dds {
namespace {

TEST(Convert, ARotorFaultGoesThroughItsCommandUnchanged) {
  dynamics::RotorFault f;
  f.condition = dynamics::FaultCondition::kLossSignal;
  f.rotor = 3;
  f.severity = 0.375;
  f.onset_s = 12.345678901;
  f.duration_s = 2.5;
  f.ramp_s = 4.0;
  f.vibration_force = 10.0;
  f.dropout_mean_s = 0.07;
  f.seed = 987654321;
  const rotorguard::FaultCommand c = to_idl(f, 7, 2);
  EXPECT_EQ(c.vehicle_id(), 7u);
  EXPECT_EQ(c.event_id(), 2u);
  EXPECT_EQ(c.condition(), rotorguard::CONDITION_LOSS_SIGNAL);
  EXPECT_EQ(c.onset_ns(), 12'345'678'901ull);
  EXPECT_EQ(c.duration_ns(), 2'500'000'000ull);
  const dynamics::RotorFault g = from_idl(c);
  EXPECT_EQ(g.condition, f.condition);
  EXPECT_EQ(g.rotor, 3);
  EXPECT_EQ(g.severity, f.severity);
  EXPECT_NEAR(g.onset_s, f.onset_s, 1e-12);
  EXPECT_EQ(g.duration_s, 2.5);
  EXPECT_EQ(g.ramp_s, 4.0);
  EXPECT_EQ(g.vibration_force, 10.0);
  EXPECT_EQ(g.dropout_mean_s, 0.07);
  EXPECT_EQ(g.seed, 987654321u);
}

TEST(Convert, AWindChangeKeepsItsGustsInOrder) {
  dynamics::WindParams w;
  w.speed = 6.5;
  w.direction = 1.25;
  w.turbulence_w20 = 3.0;
  w.gusts = {{10.0, 2.0, 4.0, 0.5, -1.0}, {20.0, 1.0, 8.0, 2.0, 0.5}};
  const rotorguard::WindCommand c = to_idl(w, 4, 1, 30.0);
  EXPECT_EQ(c.at_ns(), 30'000'000'000ull);
  ASSERT_EQ(c.gusts().size(), 2u);
  const dynamics::WindParams back = from_idl(c);
  EXPECT_EQ(back.speed, 6.5);
  EXPECT_EQ(back.direction, 1.25);
  EXPECT_EQ(back.turbulence_w20, 3.0);
  ASSERT_EQ(back.gusts.size(), 2u);
  EXPECT_EQ(back.gusts[1].onset, 20.0);
  EXPECT_EQ(back.gusts[1].amplitude, 8.0);
  EXPECT_EQ(back.gusts[0].down, -1.0);
}

TEST(Convert, TheVehicleStateAndItsPhaseGoThroughBitForBit) {
  dynamics::RigidBodyState s;
  s.position = {1.5, -2.25, -10.0};
  s.velocity = {0.1, 0.2, -0.3};
  s.attitude = Eigen::Quaterniond(0.9, 0.1, -0.2, 0.3).normalized();
  s.angular_velocity = {0.01, -0.02, 0.5};
  s.rotor_speed = {600.0, 610.0, 620.0, 630.0};
  s.phase = dynamics::Phase::kCrashed;
  s.battery_voltage = 15.2;
  s.battery_current = 21.0;
  s.wind = {3.0, -1.0, 0.25};
  rotorguard::VehicleState m;
  fill(m, s);
  EXPECT_EQ(m.phase(), rotorguard::PHASE_CRASHED);
  const dynamics::RigidBodyState r = from_idl(m);
  EXPECT_EQ(r.position, s.position);
  EXPECT_EQ(r.velocity, s.velocity);
  EXPECT_EQ(r.attitude.coeffs(), s.attitude.coeffs());
  EXPECT_EQ(r.angular_velocity, s.angular_velocity);
  EXPECT_EQ(r.rotor_speed, s.rotor_speed);
  EXPECT_EQ(r.phase, s.phase);
  EXPECT_EQ(r.battery_voltage, 15.2);
  EXPECT_EQ(r.wind, s.wind);
  for (auto p : {dynamics::Phase::kLanded, dynamics::Phase::kAirborne, dynamics::Phase::kCrashed,
                 dynamics::Phase::kFinished}) {
    EXPECT_EQ(from_idl(to_idl(p)), p);
  }
}

TEST(Convert, SimulationTimeRoundsToTheNearestNanosecond) {
  EXPECT_EQ(to_ns(0.0), 0u);
  EXPECT_EQ(to_ns(-1.0), 0u);
  EXPECT_EQ(to_ns(0.002), 2'000'000u);
  EXPECT_EQ(to_ns(1.0000000004), 1'000'000'000u);
  EXPECT_EQ(to_ns(1.0000000006), 1'000'000'001u);
  EXPECT_EQ(to_s(1'500'000'000u), 1.5);
}

}  // namespace
}  // namespace rotorguard::dds
