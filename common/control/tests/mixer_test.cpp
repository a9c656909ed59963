// QuadMixer on the Iris: allocation round trip, hover, and the airmode-off
// saturation priority (roll/pitch before yaw, thrust only reduced).
#include "control/mixer.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "iris_params.hpp"

namespace rotorguard::control {
namespace {

using test::iris_params;

class MixerTest : public ::testing::Test {
 protected:
  dynamics::VehicleParams vehicle = iris_params();
  QuadMixer mixer{vehicle};
  double hover = vehicle.mass * dynamics::kGravity;  // [N]
};

bool none(const AxisSaturation& s) { return !s.positive && !s.negative; }

TEST_F(MixerTest, AllocationMatchesGeometry) {
  // Rotor 1 (front-right, CCW): more thrust rolls left (-x), pitches up (+y),
  // and its drag torque yaws the body +z (docs/architecture.md).
  const Eigen::Matrix4d& b = mixer.allocation();
  EXPECT_DOUBLE_EQ(b(kRoll, 0), -0.22);
  EXPECT_DOUBLE_EQ(b(kPitch, 0), 0.13);
  EXPECT_DOUBLE_EQ(b(kYaw, 0), 0.06);
  EXPECT_DOUBLE_EQ(b(kYaw, 2), -0.06);
  EXPECT_TRUE((b * mixer.allocation_inverse()).isIdentity(1e-12));
  EXPECT_NEAR(mixer.max_rotor_thrust(), 5.84e-6 * 1100.0 * 1100.0, 1e-12);  // 7.0664 N
}

TEST_F(MixerTest, RoundTripUnsaturated) {
  // Moderate demands around hover: every one must come back exactly.
  const Eigen::Vector4d cases[] = {
      {0.0, 0.0, 0.0, hover},   {0.3, 0.0, 0.0, hover},  {0.0, -0.4, 0.0, hover},
      {0.0, 0.0, 0.2, hover},   {0.25, -0.2, -0.15, 12.0}, {-0.1, 0.1, 0.05, 20.0}};
  for (const Eigen::Vector4d& w : cases) {
    const MixerOutput out = mixer.mix(w[kThrust], w.head<3>());
    EXPECT_TRUE(out.wrench_achieved.isApprox(w, 1e-9)) << w.transpose() << " -> "
                                                       << out.wrench_achieved.transpose();
    EXPECT_TRUE(mixer.wrench(out.rotor_thrust).isApprox(w, 1e-9));
    EXPECT_TRUE(none(out.saturation.roll) && none(out.saturation.pitch) && none(out.saturation.yaw) &&
                none(out.saturation.thrust));
  }
}

TEST_F(MixerTest, HoverThrustAndCommand) {
  const MixerOutput out = mixer.mix(hover, Eigen::Vector3d::Zero());
  const double per_rotor = hover / 4.0;                           // 3.678 N
  const double u = std::sqrt(per_rotor / mixer.max_rotor_thrust());  // thrust-linearising command
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(out.rotor_thrust[i], per_rotor, 1e-12);
    EXPECT_NEAR(out.command[i], u, 1e-12);
    EXPECT_NEAR(out.command[i], 0.7216, 1e-3);
    // Rotor speed u * wmax gives back the thrust.
    EXPECT_NEAR(vehicle.thrust_constant * std::pow(out.command[i] * vehicle.max_rotor_speed, 2), per_rotor, 1e-9);
  }
}

TEST_F(MixerTest, SaturationKeepsRollPitchDropsYawFirst) {
  // 1.2 N m roll and 0.5 N m pitch fit at hover; 0.8 N m of yaw on top does not.
  const Eigen::Vector3d torque(1.2, 0.5, 0.8);
  const MixerOutput out = mixer.mix(hover, torque);
  EXPECT_NEAR(out.wrench_achieved[kRoll], 1.2, 1e-9);
  EXPECT_NEAR(out.wrench_achieved[kPitch], 0.5, 1e-9);
  EXPECT_NEAR(out.wrench_achieved[kThrust], hover, 1e-9);
  EXPECT_GT(out.wrench_achieved[kYaw], 0.0);  // as much yaw as fits, same sign
  EXPECT_LT(out.wrench_achieved[kYaw], 0.8);
  EXPECT_TRUE(out.saturation.yaw.positive);
  EXPECT_FALSE(out.saturation.yaw.negative);
  EXPECT_TRUE(none(out.saturation.roll) && none(out.saturation.pitch) && none(out.saturation.thrust));
  for (double t : out.rotor_thrust) {
    EXPECT_GE(t, 0.0);
    EXPECT_LE(t, mixer.max_rotor_thrust());
  }
}

TEST_F(MixerTest, RollBeyondAuthorityIsScaledAndFlagged) {
  // 5 N m of roll is beyond the Iris (~3 N m at zero collective margin): roll is
  // scaled down, pitch with it in proportion, yaw dropped, thrust not raised.
  const MixerOutput out = mixer.mix(hover, Eigen::Vector3d(5.0, 1.0, 0.3));
  const Eigen::Vector4d& w = out.wrench_achieved;
  EXPECT_GT(w[kRoll], 0.5);
  EXPECT_LT(w[kRoll], 5.0);
  EXPECT_NEAR(w[kPitch] / w[kRoll], 1.0 / 5.0, 1e-6);
  EXPECT_LE(w[kThrust], hover + 1e-9);
  EXPECT_TRUE(out.saturation.roll.positive);
  EXPECT_TRUE(out.saturation.pitch.positive);
  EXPECT_FALSE(out.saturation.roll.negative);
}

TEST_F(MixerTest, ThrustAboveMaximumIsReducedTorquesKept) {
  const MixerOutput out = mixer.mix(40.0, Eigen::Vector3d(0.3, -0.2, 0.0));  // > 4 x 7.07 N
  EXPECT_NEAR(out.wrench_achieved[kRoll], 0.3, 1e-9);
  EXPECT_NEAR(out.wrench_achieved[kPitch], -0.2, 1e-9);
  EXPECT_LT(out.wrench_achieved[kThrust], 4.0 * mixer.max_rotor_thrust());
  EXPECT_TRUE(out.saturation.thrust.positive);
}

TEST_F(MixerTest, NoTorqueAtZeroThrust) {
  // Airmode off: the collective is never raised to make room for attitude.
  const MixerOutput out = mixer.mix(0.0, Eigen::Vector3d(0.2, 0.2, 0.1));
  for (double t : out.rotor_thrust) EXPECT_NEAR(t, 0.0, 1e-9);  // bisection residue
  EXPECT_TRUE(out.saturation.roll.positive);
  EXPECT_TRUE(out.saturation.pitch.positive);
  EXPECT_TRUE(out.saturation.yaw.positive);
}

TEST_F(MixerTest, NonFiniteInputGivesZeroTorque) {
  const MixerOutput out = mixer.mix(hover, Eigen::Vector3d(std::nan(""), 0.0, 0.0));
  EXPECT_TRUE(out.wrench_achieved.head<3>().isZero(1e-9));
}

TEST(MixerGeometry, SingularLayoutThrows) {
  dynamics::VehicleParams v = iris_params();
  for (auto& r : v.rotors) r.position = {0.1, 0.1, 0.0};  // all rotors in one place
  EXPECT_THROW(QuadMixer{v}, std::invalid_argument);
}

// Fault tolerance: a weak rotor is asked for more and the wrench kept.
TEST_F(MixerTest, AWeakRotorIsCommandedHarderAndRollPitchAndThrustAreKept) {
  mixer.set_effectiveness({0.6, 1.0, 1.0, 1.0});
  const MixerOutput out = mixer.mix(hover, {0.05, -0.03, 0.0});
  EXPECT_NEAR(out.wrench_achieved[kRoll], 0.05, 1e-3);
  EXPECT_NEAR(out.wrench_achieved[kPitch], -0.03, 1e-3);
  EXPECT_NEAR(out.wrench_achieved[kThrust], hover, 1e-2);
  // What rotor 1 gives is 60% of what it is asked: it is asked more than the others.
  EXPECT_GT(out.rotor_thrust[0], out.rotor_thrust[1]);
  EXPECT_NEAR(mixer.wrench(out.rotor_thrust)[kThrust],
              0.6 * out.rotor_thrust[0] + out.rotor_thrust[1] + out.rotor_thrust[2] + out.rotor_thrust[3], 1e-9);
}

// 70% lost: hover with zero yaw torque does not fit; the mixer gives up yaw
// before thrust (the nominal allocator cuts the collective to keep yaw).
TEST_F(MixerTest, AVeryWeakRotorCostsYawNotThrust) {
  mixer.set_effectiveness({0.3, 1.0, 1.0, 1.0});
  const MixerOutput out = mixer.mix(hover, {0.0, 0.0, 0.0});
  EXPECT_NEAR(out.wrench_achieved[kThrust], hover, 1e-2);
  EXPECT_NEAR(out.wrench_achieved[kRoll], 0.0, 1e-2);
  EXPECT_NEAR(out.wrench_achieved[kPitch], 0.0, 1e-2);
  EXPECT_LT(out.wrench_achieved[kYaw], -0.1);  // the strong pair's drag torque
  EXPECT_TRUE(out.saturation.yaw.negative || out.saturation.yaw.positive);
}

TEST_F(MixerTest, ALostRotorGetsNothingAndYawIsGivenUp) {
  mixer.set_effectiveness({1.0, 0.0, 1.0, 1.0});
  EXPECT_EQ(mixer.lost_rotor(), 1);
  const MixerOutput out = mixer.mix(0.8 * hover, {0.0, 0.0, 0.1});
  EXPECT_EQ(out.command[1], 0.0);
  EXPECT_TRUE(out.saturation.yaw.positive && out.saturation.yaw.negative);
  EXPECT_NEAR(out.wrench_achieved[kThrust], 0.8 * hover, 0.05);
  for (double c : out.command) EXPECT_TRUE(c >= 0.0 && c <= 1.0);
}

TEST_F(MixerTest, BackToNominalIsTheNominalAllocatorExactly) {
  const MixerOutput before = mixer.mix(hover, {0.2, -0.1, 0.05});
  mixer.set_effectiveness({1.0, 0.0, 1.0, 1.0});
  mixer.set_effectiveness({1.0, 1.0, 1.0, std::nan("")});  // NaN: nominal
  EXPECT_EQ(mixer.lost_rotor(), -1);
  const MixerOutput after = mixer.mix(hover, {0.2, -0.1, 0.05});
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(before.command[i], after.command[i]);
}

}  // namespace
}  // namespace rotorguard::control
