// The controller's own rotor effectiveness estimate, on torques worked out
// here from the vehicle's geometry: a balanced hover and a body turned by
// slowly varying thrusts.
#include <gtest/gtest.h>

#include <cmath>

#include "control/effectiveness.hpp"
#include "control/mixer.hpp"
#include "iris_params.hpp"

namespace rotorguard::control {
namespace {

constexpr double kDt = 0.004;

// The thrusts a mixer that knows rotor `weak` gives `e` asks for a hover
// with no torque: the weak rotor's share over e, the body's rates stay 0.
std::array<double, 4> balanced(const dynamics::VehicleParams& v, int weak, double e) {
  QuadMixer m(v);
  std::array<double, 4> eff{1, 1, 1, 1};
  eff[std::size_t(weak - 1)] = e;
  m.set_effectiveness(eff);
  return m.mix(v.mass * dynamics::kGravity, Eigen::Vector3d::Zero()).rotor_thrust;
}

TEST(Effectiveness, ABalancedHoverOnAWeakRotorTellsItsShare) {
  const auto v = test::iris_params();
  for (int weak = 1; weak <= 4; ++weak) {
    for (double e : {0.3, 0.6, 0.9}) {
      EffectivenessEstimator est(v);
      const auto asked = balanced(v, weak, e);
      for (int k = 0; k < int(0.4 / kDt); ++k) est.update(Eigen::Vector3d::Zero(), asked, kDt);
      EXPECT_TRUE(std::isnan(est.estimate(weak))) << "before the warm-up";
      for (int k = 0; k < int(3.0 / kDt); ++k) est.update(Eigen::Vector3d::Zero(), asked, kDt);
      EXPECT_NEAR(est.estimate(weak), e, 1e-3) << "rotor " << weak;
      est.restart();
      EXPECT_TRUE(std::isnan(est.estimate(weak))) << "restarted: no data since";
    }
  }
  EffectivenessEstimator est(v);
  EXPECT_TRUE(std::isnan(est.estimate(0)));
  EXPECT_TRUE(std::isnan(est.estimate(5)));
}

// Thrusts varying at 0.2 Hz (slow beside the motors' lag) turn a free body:
// its rates integrate the torque the true effectiveness gives, and the
// estimate finds it from the rates alone.
TEST(Effectiveness, ATurningBodyTellsItsWeakRotor) {
  auto v = test::iris_params();
  const int weak = 3;
  const double e = 0.45;
  EffectivenessEstimator est(v);
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  const double hover = v.mass * dynamics::kGravity / 4;
  for (int k = 0; k < int(6.0 / kDt); ++k) {
    const double t = k * kDt;
    std::array<double, 4> asked;
    for (std::size_t i = 0; i < 4; ++i) asked[i] = hover * (1.0 + 0.05 * std::sin(2 * M_PI * 0.2 * t + 1.3 * double(i)));
    est.update(w, asked, kDt);
    Eigen::Vector3d torque = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < 4; ++i) {
      const double given = asked[i] * (int(i) == weak - 1 ? e : 1.0);
      torque.x() += -v.rotors[i].position.y() * given;
      torque.y() += v.rotors[i].position.x() * given;
    }
    const Eigen::Vector3d iw = v.inertia.cwiseProduct(w);
    w += kDt * (torque - w.cross(iw)).cwiseQuotient(v.inertia);
  }
  EXPECT_NEAR(est.estimate(weak), e, 0.03);
}

}  // namespace
}  // namespace rotorguard::control
