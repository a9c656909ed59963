// Each rotor fault leaves its physical signature in the dynamics and the IMU.
// The vehicle hangs at hover speed far above the ground with its commands held
// (no controller), so that what changes is the fault alone.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <vector>

#include "dynamics/vehicle_sim.hpp"

namespace rotorguard::dynamics {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Hover {
  VehicleParams p = no_imbalance(VehicleParams::iris());
  // The fault alone: propellers without their residual imbalance.
  static VehicleParams no_imbalance(VehicleParams v) {
    for (auto& r : v.rotors) r.imbalance = 0.0;
    return v;
  }
  double w = std::sqrt(p.hover_thrust_per_rotor() / p.thrust_constant);
  double u = w / p.max_rotor_speed;
  RigidBodyState start() const {
    RigidBodyState s;
    s.position = {0, 0, -1000};
    s.phase = Phase::kAirborne;
    s.rotor_speed.fill(w);
    return s;
  }
  MotorCommands command() const { return {u, u, u, u}; }
};


TEST(RotorFault, FailureRemovesThrustAndDragAndYawDivergesTheExpectedWay) {
  Hover h;
  VehicleSimulator sim(h.p, h.start(), 0.0);
  sim.set_faults(FaultSchedule({{FaultCondition::kFailure, 1, 1.0, 0.5}}));
  sim.set_command(h.command());
  sim.advance_to(0.5 - 1e-6);
  EXPECT_LT(sim.state().angular_velocity.norm(), 1e-6);
  sim.advance_to(0.6);
  // Rotor 1 (front-right, CCW) gone: the remaining drag torques are rotor 2's +km T
  // against rotors 3 and 4's -km T each, so the nose turns left (yaw rate < 0,
  // FRD); losing its thrust on the front-right rolls right and pitches down.
  EXPECT_LT(sim.state().angular_velocity.z(), -0.01);
  EXPECT_GT(sim.state().angular_velocity.x(), 0.1);
  EXPECT_LT(sim.state().angular_velocity.y(), -0.1);
  const FaultLabel l = sim.label(0.55);
  EXPECT_EQ(l.condition, FaultCondition::kFailure);
  EXPECT_EQ(l.rotor, 1);
}

TEST(RotorFault, AbruptLossStepsAtOnsetAndLabelChangesOnThatInstant) {
  Hover h;
  FaultSchedule f({{FaultCondition::kAbrupt, 2, 0.4, 1.0}});
  EXPECT_DOUBLE_EQ(f.effectiveness(1, 1.0 - 1e-9), 1.0);
  EXPECT_DOUBLE_EQ(f.effectiveness(1, 1.0), 0.6);
  EXPECT_DOUBLE_EQ(f.effectiveness(0, 1.0), 1.0);  // other rotors untouched
  EXPECT_EQ(f.label(1.0 - 1e-9).condition, FaultCondition::kHover);
  EXPECT_EQ(f.label(1.0).condition, FaultCondition::kAbrupt);
  EXPECT_EQ(f.label(1.0).rotor, 2);

  VehicleSimulator sim(h.p, h.start(), 0.0);
  sim.set_faults(std::move(f));
  sim.set_command(h.command());
  sim.advance_to(1.0);
  const double z_at_onset = sim.state().position.z();
  EXPECT_NEAR(z_at_onset, -1000.0, 1e-6);  // nothing happened before the onset
  sim.advance_to(1.2);
  // 40% of one rotor's thrust lost: 10% of the weight, the vehicle sinks.
  EXPECT_GT(sim.state().position.z(), z_at_onset + 0.01);
}

TEST(RotorFault, StabilizeRampsLinearlyToItsSeverity) {
  FaultSchedule f({{FaultCondition::kStabilize, 3, 0.3, 2.0, 0.0, 4.0}});
  EXPECT_DOUBLE_EQ(f.effectiveness(2, 1.9), 1.0);
  EXPECT_NEAR(f.effectiveness(2, 3.0), 1.0 - 0.3 * 0.25, 1e-12);
  EXPECT_NEAR(f.effectiveness(2, 4.0), 1.0 - 0.3 * 0.5, 1e-12);
  EXPECT_NEAR(f.effectiveness(2, 6.0), 0.7, 1e-12);
  EXPECT_NEAR(f.effectiveness(2, 60.0), 0.7, 1e-12);
  double last = 1.0;
  for (double t = 2.0; t < 7.0; t += 0.01) {
    EXPECT_LE(f.effectiveness(2, t), last + 1e-15);
    last = f.effectiveness(2, t);
  }
  EXPECT_FALSE(f.next_jump(0.0, 100.0));  // a ramp is no jump
}

// Two faults at once: the label stays the first active fault's (one of the
// 21), and every rotor says its own condition and remaining effectiveness.
TEST(RotorFault, EveryRotorSaysItsOwnConditionAndRemainingEffectiveness) {
  FaultSchedule f({{FaultCondition::kStabilize, 2, 0.4, 2.0, 0.0, 4.0},
                   {FaultCondition::kAbrupt, 4, 0.3, 3.0},
                   {FaultCondition::kLossSignal, 1, 0.2, 5.0, 1.0}});
  const FaultLabel before = f.label(1.0);
  EXPECT_EQ(before.condition, FaultCondition::kHover);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(before.conditions[i], FaultCondition::kHover);
    EXPECT_EQ(before.effectiveness[i], 1.0);
  }
  const FaultLabel both = f.label(4.0);  // stabilize half-way up its ramp, abrupt since 3 s
  EXPECT_EQ(both.condition, FaultCondition::kStabilize);
  EXPECT_EQ(both.rotor, 2);
  EXPECT_EQ(both.conditions[0], FaultCondition::kHover);
  EXPECT_EQ(both.conditions[1], FaultCondition::kStabilize);
  EXPECT_NEAR(both.effectiveness[1], 1.0 - 0.4 * 0.5, 1e-12);
  EXPECT_EQ(both.conditions[2], FaultCondition::kHover);
  EXPECT_EQ(both.conditions[3], FaultCondition::kAbrupt);
  EXPECT_NEAR(both.effectiveness[3], 0.7, 1e-12);
  const FaultLabel three = f.label(5.5);  // the loss of signal too, for its second
  EXPECT_EQ(three.conditions[0], FaultCondition::kLossSignal);
  EXPECT_NEAR(three.effectiveness[0], 0.8, 1e-12);  // the share of time with signal
  EXPECT_EQ(f.label(6.5).conditions[0], FaultCondition::kHover);
  EXPECT_EQ(remaining_effectiveness(FaultCondition::kFailure, 0.2), 0.0);
  EXPECT_EQ(remaining_effectiveness(FaultCondition::kDestabilize, 0.8), 1.0);
}

TEST(RotorFault, LossSignalDropsOutForShortRandomIntervals) {
  Hover h;
  const double dt = 0.004;
  FaultSchedule f({{FaultCondition::kLossSignal, 4, 0.2, 0.0, 0.0, 5.0, 2.0, 0.05, 7}});
  int lost = 0, runs = 0, steps = 0;
  bool prev = false;
  for (double t = 0; t < 120.0; t += dt, ++steps) {
    const bool l = f.signal_lost(3, t, dt);
    EXPECT_FALSE(f.signal_lost(0, t, dt));  // other rotors keep their signal
    lost += l;
    runs += (l && !prev);
    prev = l;
  }
  const double duty = static_cast<double>(lost) / steps;
  const double mean_drop = dt * lost / std::max(runs, 1);
  EXPECT_NEAR(duty, 0.2, 0.04);
  EXPECT_NEAR(mean_drop, 0.05, 0.015);

  // In the dynamics: during a drop-out the ESC sees no command, the motor winds down.
  VehicleSimulator sim(h.p, h.start(), 0.0);
  sim.set_faults(FaultSchedule({{FaultCondition::kLossSignal, 4, 0.5, 0.0, 0.0, 5.0, 2.0, 0.05, 3}}));
  double min_ratio = 1.0;
  for (int k = 0; k < 250; ++k) {
    sim.set_command(h.command(), dt);
    sim.advance_to((k + 1) * dt);
    min_ratio = std::min(min_ratio, sim.state().rotor_speed[3] / sim.state().rotor_speed[0]);
  }
  EXPECT_LT(min_ratio, 0.8);
}

TEST(RotorFault, DestabilizePutsASpectralPeakAtTheRotorFrequency) {
  Hover h;
  VehicleSimulator sim(h.p, h.start(), 0.0);
  sim.set_faults(FaultSchedule({{FaultCondition::kDestabilize, 1, 0.3, 0.0}}));
  sim.set_command(h.command());
  // True specific force sampled at the IMU rate, 2 s.
  const double rate = 500.0;
  const int n = 1000;
  std::vector<double> ax(n);
  for (int k = 0; k < n; ++k) {
    sim.advance_to((k + 1) / rate);
    ax[k] = sim.specific_force().x();
  }
  // One-sided DFT magnitude; the strongest line above 5 Hz.
  double best_f = 0, best = 0;
  for (int b = 10; b < n / 2; ++b) {
    std::complex<double> acc = 0;
    for (int k = 0; k < n; ++k) acc += ax[k] * std::polar(1.0, -2 * kPi * b * k / n);
    if (std::abs(acc) > best) {
      best = std::abs(acc);
      best_f = b * rate / n;
    }
  }
  const double rotor_hz = h.w / (2 * kPi);  // once per revolution, ~126 Hz at hover
  EXPECT_NEAR(best_f, rotor_hz, 2.0);
  // Healthy rotors leave no such line.
  VehicleSimulator healthy(h.p, h.start(), 0.0);
  healthy.set_command(h.command());
  double peak_healthy = 0;
  std::vector<double> hx(n);
  for (int k = 0; k < n; ++k) {
    healthy.advance_to((k + 1) / rate);
    hx[k] = healthy.specific_force().x();
  }
  std::complex<double> acc = 0;
  const int b = static_cast<int>(std::lround(best_f * n / rate));
  for (int k = 0; k < n; ++k) acc += hx[k] * std::polar(1.0, -2 * kPi * b * k / n);
  peak_healthy = std::abs(acc);
  EXPECT_LT(peak_healthy, 1e-3 * best);
}

TEST(RotorFault, ConditionNamesAreDesignMdsAndRoundTrip) {
  for (const char* name : {"hover", "stabilize", "abrupt", "destabilize", "loss_signal", "failure"}) {
    const auto c = parse_condition(name);
    ASSERT_TRUE(c) << name;
    EXPECT_STREQ(condition_name(*c), name);
  }
  EXPECT_FALSE(parse_condition("rotor abrupt"));
}

}  // namespace
}  // namespace rotorguard::dynamics
