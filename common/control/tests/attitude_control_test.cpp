// Attitude loops (paper Table 1 rows 1, 3, 5): tilt P on the quaternion error,
// yaw PID with wrap-around, anti-windup on the mixer's yaw flags.
#include <gtest/gtest.h>

#include <cmath>

#include "control/attitude_control.hpp"
#include "control/position_control.hpp"

namespace rotorguard::control {
namespace {

constexpr double kDt = 0.004;  // 250 Hz
constexpr double kPi = 3.14159265358979323846;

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
  for (int k = 0; k < 250; ++k) (void)ac.update(yaw_quat(0.0), yaw_quat(0.2), 0.0, kDt, sat, false);
  EXPECT_DOUBLE_EQ(ac.yaw_integral(), 0.0);  // 1 s of 0.2 rad error, saturated: nothing
  for (int k = 0; k < 250; ++k) (void)ac.update(yaw_quat(0.0), yaw_quat(0.2), 0.0, kDt, {}, false);
  EXPECT_NEAR(ac.yaw_integral(), 4.28 * 0.2 * 1.0, 1e-9);  // unsaturated: Ki * e * t
  for (int k = 0; k < 2500; ++k) (void)ac.update(yaw_quat(0.0), yaw_quat(0.2), 0.0, kDt, {}, false);
  EXPECT_DOUBLE_EQ(ac.yaw_integral(), 1.5);  // clamped at the set's limit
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
