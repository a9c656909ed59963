#include <gtest/gtest.h>

#include "dynamics/battery.hpp"
#include "dynamics/vehicle.hpp"

namespace rotorguard::dynamics {
namespace {

TEST(Battery, HoverDrawsAPlausibleCurrentAndTheVoltageSags) {
  Battery b;
  const double hover = VehicleParams::iris().hover_thrust_per_rotor();
  const double voc = b.open_circuit_voltage();  // before the step drains any charge
  b.step(Eigen::Vector4d::Constant(hover), 0.004);
  // Momentum theory for 4 x 3.68 N on 10-inch props, FM 0.6, 80% drive: ~170 W,
  // about 14 A from a full 3S pack (a real Iris hovers at 12-18 A).
  EXPECT_GT(b.current(), 10.0);
  EXPECT_LT(b.current(), 20.0);
  EXPECT_NEAR(b.voltage(), voc - 0.03 * b.current(), 1e-9);
  const double v_hover = b.voltage();
  b.step(Eigen::Vector4d::Constant(2 * hover), 0.004);  // climbing hard: more current, lower voltage
  EXPECT_GT(b.current(), 2.0 * 10.0);
  EXPECT_LT(b.voltage(), v_hover);
}

TEST(Battery, ChargeDrainsWithCurrent) {
  Battery b;
  const double hover = VehicleParams::iris().hover_thrust_per_rotor();
  for (int k = 0; k < 60 * 250; ++k) b.step(Eigen::Vector4d::Constant(hover), 0.004);  // one minute
  // ~14 A for 60 s from 5.1 Ah: about 4.6% of the charge.
  EXPECT_LT(b.state_of_charge(), 0.97);
  EXPECT_GT(b.state_of_charge(), 0.93);
  EXPECT_LT(b.open_circuit_voltage(), 12.6);
}

}  // namespace
}  // namespace rotorguard::dynamics
