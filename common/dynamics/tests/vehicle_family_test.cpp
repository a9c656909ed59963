// The vehicle family: draws reproducible from (seed, id), within the family's
// ranges and physically whole, and written as a vehicle file that loads back
// to the last bit.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "dynamics/vehicle_family.hpp"

namespace rotorguard::dynamics {
namespace {

// Tests run in the source tree.
const std::string kFamily = "config/vehicles/quadx-family.yaml";

TEST(VehicleFamily, DrawsAreReproducibleAndDifferPerVehicleAndSeed) {
  const VehicleFamily f = load_vehicle_family(kFamily);
  EXPECT_EQ(f.name, "quadx-0.5-3kg");
  EXPECT_DOUBLE_EQ(f.base.mass, 1.5);
  const DrawnVehicle a = draw_vehicle(f, 7, 3), b = draw_vehicle(f, 7, 3);
  EXPECT_EQ(vehicle_yaml(a.params, a.pipeline_path), vehicle_yaml(b.params, b.pipeline_path));
  EXPECT_NE(draw_vehicle(f, 7, 4).params.mass, a.params.mass);
  EXPECT_NE(draw_vehicle(f, 8, 3).params.mass, a.params.mass);
}

TEST(VehicleFamily, EveryDrawIsInItsRangesAndCanFly) {
  const VehicleFamily f = load_vehicle_family(kFamily);
  double lightest = 1e9, heaviest = 0;
  for (std::uint32_t id = 1; id <= 500; ++id) {
    const VehicleParams p = draw_vehicle(f, 11, id).params;
    SCOPED_TRACE(p.name);
    ASSERT_GE(p.mass, 0.5);
    ASSERT_LE(p.mass, 3.0);
    lightest = std::min(lightest, p.mass), heaviest = std::max(heaviest, p.mass);
    const double twr = p.max_thrust_per_rotor() * kRotors / (p.mass * kGravity);
    EXPECT_GE(twr, 1.8 - 1e-9);
    EXPECT_LE(twr, 2.8 + 1e-9);
    // The arm grows with the mass: (m / 1.5)^0.5 within the size jitter.
    const double arm = p.rotors[0].position.head<2>().norm() / f.base.rotors[0].position.head<2>().norm();
    EXPECT_NEAR(arm / std::sqrt(p.mass / 1.5), 1.0, 0.1 + 1e-9);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(p.inertia[i] / (f.base.inertia[i] * p.mass / 1.5 * arm * arm), 1.0, 0.15 + 1e-9);
    EXPECT_NEAR(p.max_rotor_speed * arm / f.base.max_rotor_speed, 1.0, 0.1 + 1e-9);
    EXPECT_GE(p.motor_tau_down / p.motor_tau_up, 1.6 - 1e-9);
    for (const Rotor& r : p.rotors) {
      EXPECT_GE(r.imbalance / p.hover_thrust_per_rotor(), 0.03 - 1e-12);
      EXPECT_LE(r.imbalance / p.hover_thrust_per_rotor(), 0.12 + 1e-12);
    }
    EXPECT_EQ(p.rotors[0].direction, f.base.rotors[0].direction);
    const double g = p.imu.gyro_noise_density / f.base.imu.gyro_noise_density;
    EXPECT_GE(g, 0.5 - 1e-12);
    EXPECT_LE(g, 3.0 + 1e-12);
  }
  EXPECT_LT(lightest, 0.6) << "500 draws span the family";
  EXPECT_GT(heaviest, 2.9);
}

TEST(VehicleFamily, AVehicleFileOfADrawLoadsBackToTheBit) {
  const VehicleFamily f = load_vehicle_family(kFamily);
  const DrawnVehicle d = draw_vehicle(f, 5, 17);
  const auto path = std::filesystem::temp_directory_path() / "rotorguard-vehicle-family-test.yaml";
  std::ofstream(path) << vehicle_yaml(d.params, d.pipeline_path, "a drawn vehicle");
  const VehicleParams p = load_vehicle(path.string());
  std::filesystem::remove(path);
  EXPECT_EQ(p.name, d.params.name);
  EXPECT_EQ(p.mass, d.params.mass);
  EXPECT_EQ(p.inertia, d.params.inertia);
  EXPECT_EQ(p.thrust_constant, d.params.thrust_constant);
  EXPECT_EQ(p.max_rotor_speed, d.params.max_rotor_speed);
  EXPECT_EQ(p.motor_tau_down, d.params.motor_tau_down);
  EXPECT_EQ(p.linear_drag, d.params.linear_drag);
  EXPECT_EQ(p.imu.accel_random_walk, d.params.imu.accel_random_walk);
  for (int i = 0; i < kRotors; ++i) {
    EXPECT_EQ(p.rotors[std::size_t(i)].position, d.params.rotors[std::size_t(i)].position);
    EXPECT_EQ(p.rotors[std::size_t(i)].imbalance, d.params.rotors[std::size_t(i)].imbalance);
    EXPECT_EQ(p.rotors[std::size_t(i)].direction, d.params.rotors[std::size_t(i)].direction);
  }
}

TEST(VehicleFamily, BadFamiliesAreRefusedWithFileLineAndKey) {
  const auto path = std::filesystem::temp_directory_path() / "rotorguard-bad-family.yaml";
  std::ofstream(path) << "name: bad\nbase: " << std::filesystem::absolute("config/vehicles/iris.yaml").string()
                      << "\nmass: [3.0, 0.5]\n";
  try {
    (void)load_vehicle_family(path.string());
    FAIL();
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("rotorguard-bad-family.yaml:3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("mass"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace rotorguard::dynamics
