// Roll/pitch rate PI (paper Table 1 rows 2, 4) and the attitude loops: anti-windup
// on the mixer's flags, integrator clamp, bumpless gain switch, yaw wrap-around.
#include <gtest/gtest.h>

#include <cmath>

#include "control/attitude_control.hpp"
#include "control/position_control.hpp"
#include "control/rate_control.hpp"

namespace rotorguard::control {
namespace {

constexpr double kDt = 0.004;  // 250 Hz
constexpr double kPi = 3.14159265358979323846;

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

TEST(Attitude, WrapPi) {
  EXPECT_NEAR(wrap_pi(1.5 * kPi), -0.5 * kPi, 1e-12);
  EXPECT_NEAR(wrap_pi(-1.5 * kPi), 0.5 * kPi, 1e-12);
  EXPECT_NEAR(wrap_pi(7.0), 7.0 - 2.0 * kPi, 1e-12);
  EXPECT_NEAR(wrap_pi(0.3), 0.3, 1e-15);
  EXPECT_NEAR(wrap_pi(-20.0 * kPi + 0.1), 0.1, 1e-9);
}

Eigen::Quaterniond yaw_quat(double yaw) { return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())); }

TEST(Attitude, YawErrorWrapsTheShortWay) {
  AttitudeControl ac;
  const ControllerGains g;
  ac.set_gains(g);
  // Heading 3.0 rad wanted, at -3.0 rad: the short way is -0.283 rad (through
  // +-pi), not +6 rad.
  const AttitudeOutput out = ac.update(yaw_quat(-3.0), yaw_quat(3.0), 0.0, kDt, {}, false);
  EXPECT_NEAR(out.yaw_error, 6.0 - 2.0 * kPi, 1e-9);
  EXPECT_NEAR(out.yaw_torque, 4.28 * (6.0 - 2.0 * kPi), 1e-9);
  EXPECT_TRUE(out.rate_setpoint.isZero(1e-12));  // a heading error never tilts
  // The D term acts on the measured yaw rate: 1 rad/s with no error gives -Kd.
  AttitudeControl ac2;
  ac2.set_gains(g);
  EXPECT_NEAR(ac2.update(yaw_quat(0.5), yaw_quat(0.5), 1.0, kDt, {}, false).yaw_torque, -4.28, 1e-12);
}

TEST(Attitude, YawIntegratorStopsWhenYawSaturated) {
  AttitudeControl ac;
  ac.set_gains(ControllerGains{});
  MixerSaturation sat;
  sat.yaw.positive = true;
  for (int k = 0; k < 250; ++k) (void)ac.update(yaw_quat(0.0), yaw_quat(0.5), 0.0, kDt, sat, false);
  EXPECT_DOUBLE_EQ(ac.yaw_integral(), 0.0);
  for (int k = 0; k < 250; ++k) (void)ac.update(yaw_quat(0.0), yaw_quat(0.5), 0.0, kDt, {}, false);
  EXPECT_NEAR(ac.yaw_integral(), 4.28 * 0.5 * 1.0, 1e-9);
}

TEST(Attitude, TiltErrorIsBodyFrameAndPaperGain) {
  AttitudeControl ac;
  ac.set_gains(ControllerGains{});
  // 0.1 rad of roll wanted at a 1 rad heading: a pure body-x error of 2 sin(0.05).
  const Eigen::Quaterniond q = yaw_quat(1.0);
  const Eigen::Quaterniond q_sp = q * Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()));
  const AttitudeOutput out = ac.update(q, q_sp, 0.0, kDt, {}, false);
  EXPECT_NEAR(out.tilt_error.x(), 2.0 * std::sin(0.05), 1e-12);
  EXPECT_NEAR(out.tilt_error.y(), 0.0, 1e-12);
  EXPECT_NEAR(out.rate_setpoint.x(), 8.57 * 2.0 * std::sin(0.05), 1e-12);  // Table 1 row 3
  // A large error is limited to max_rate.
  const Eigen::Quaterniond big = q * Eigen::Quaterniond(Eigen::AngleAxisd(-1.0, Eigen::Vector3d::UnitY()));
  EXPECT_NEAR(ac.update(q, big, 0.0, kDt, {}, false).rate_setpoint.y(), -3.84, 1e-12);
  // Upside down: a defined, bounded roll-out command.
  const Eigen::Quaterniond flipped(Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(tilt_error(flipped, Eigen::Quaterniond::Identity()).allFinite());
}

TEST(Attitude, AttitudeFromThrustKeepsHeading) {
  const Eigen::Vector3d body_z = Eigen::Vector3d(0.2, -0.1, 1.0).normalized();
  const Eigen::Quaterniond q = attitude_from_thrust(body_z, 0.7);
  EXPECT_TRUE((q.toRotationMatrix().col(2) - body_z).isZero(1e-12));
  EXPECT_NEAR(yaw_of(q), 0.7, 0.05);  // tilted: ZYX yaw close to the heading
  EXPECT_NEAR(yaw_of(attitude_from_thrust(Eigen::Vector3d::UnitZ(), -2.0)), -2.0, 1e-12);
}

}  // namespace
}  // namespace rotorguard::control
