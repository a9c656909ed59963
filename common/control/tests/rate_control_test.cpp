// Roll/pitch rate PI (paper Table 1 rows 2, 4): anti-windup on the mixer's flags,
// integrator clamp and freeze, bumpless gain switch.
#include <gtest/gtest.h>

#include <cmath>

#include "control/rate_control.hpp"

namespace rotorguard::control {
namespace {

constexpr double kDt = 0.004;  // 250 Hz

RateControl table1_rate() {
  const ControllerGains g;
  RateControl rc;
  rc.set_gains(g.roll_rate, g.pitch_rate);
  return rc;
}

TEST(RateControl, ProportionalThenIntegral) {
  RateControl rc = table1_rate();
  // 1 rad/s of roll-rate error: 0.04 normalised torque at once, + 0.04/s from I.
  const Eigen::Vector2d e(1.0, 0.0);
  const Eigen::Vector2d first = rc.update(Eigen::Vector2d::Zero(), e, kDt, {}, false);
  EXPECT_NEAR(first.x(), 0.04, 1e-12);
  EXPECT_NEAR(first.y(), 0.0, 1e-12);
  for (int k = 1; k < 250; ++k) (void)rc.update(Eigen::Vector2d::Zero(), e, kDt, {}, false);
  EXPECT_NEAR(rc.integral().x(), 0.04 * 1.0, 1e-9);  // 1 s of 1 rad/s error
}

TEST(RateControl, IntegratorStopsInSaturatedDirection) {
  RateControl rc = table1_rate();
  MixerSaturation sat;
  sat.roll.positive = true;  // the mixer could not give more roll torque
  const Eigen::Vector2d e(2.0, 0.0);
  for (int k = 0; k < 500; ++k) (void)rc.update(Eigen::Vector2d::Zero(), e, kDt, sat, false);
  EXPECT_DOUBLE_EQ(rc.integral().x(), 0.0);  // 2 s of positive error: no wind-up
  // Unwinding (a negative error) is still allowed while saturated positive.
  for (int k = 0; k < 25; ++k) (void)rc.update(Eigen::Vector2d::Zero(), -e, kDt, sat, false);
  EXPECT_LT(rc.integral().x(), 0.0);
  // The unsaturated pitch axis integrates normally.
  rc.reset();
  for (int k = 0; k < 25; ++k) (void)rc.update(Eigen::Vector2d::Zero(), Eigen::Vector2d(0.0, 1.0), kDt, sat, false);
  EXPECT_NEAR(rc.integral().y(), 0.04 * 0.1, 1e-9);
}

TEST(RateControl, IntegratorClampedAndFrozen) {
  RateControl rc = table1_rate();
  for (int k = 0; k < 5000; ++k) (void)rc.update(Eigen::Vector2d::Zero(), Eigen::Vector2d(3.0, -3.0), kDt, {}, false);
  EXPECT_DOUBLE_EQ(rc.integral().x(), 0.05);  // Table 1 set's limit
  EXPECT_DOUBLE_EQ(rc.integral().y(), -0.05);
  rc.reset();
  for (int k = 0; k < 100; ++k) (void)rc.update(Eigen::Vector2d::Zero(), Eigen::Vector2d(3.0, 3.0), kDt, {}, true);
  EXPECT_TRUE(rc.integral().isZero());  // frozen on the ground
}

TEST(RateControl, GainSwitchIsBumpless) {
  RateControl rc = table1_rate();
  for (int k = 0; k < 100; ++k) (void)rc.update(Eigen::Vector2d::Zero(), Eigen::Vector2d(0.5, 0.5), kDt, {}, false);
  const Eigen::Vector2d before = rc.integral();
  ControllerGains t2;
  t2.roll_rate = {0.52, 0.03, 0.0, 0.05};  // paper Table 2 row 4
  rc.set_gains(t2.roll_rate, t2.pitch_rate);
  EXPECT_TRUE(rc.integral().isApprox(before));  // the I term's output is unchanged
  // With zero error the output is the integral alone, the same before and after.
  const Eigen::Vector2d out = rc.update(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), kDt, {}, false);
  EXPECT_TRUE(out.isApprox(before));
}

}  // namespace
}  // namespace rotorguard::control
