// Physics checks of the plant model against closed-form answers.
#include <gtest/gtest.h>

#include <cmath>

#include "dynamics/imu.hpp"
#include "dynamics/vehicle_sim.hpp"

namespace rotorguard::dynamics {
namespace {

VehicleParams no_drag_iris() {
  VehicleParams p = VehicleParams::iris();
  p.linear_drag.setZero();
  p.angular_drag.setZero();
  for (auto& r : p.rotors) r.imbalance = 0.0;  // exact equilibria below
  return p;
}

RigidBodyState airborne_at(double z, double rotor_speed) {
  RigidBodyState s;
  s.position = {0, 0, z};
  s.phase = Phase::kAirborne;
  s.rotor_speed.fill(rotor_speed);
  return s;
}

TEST(Physics, HoverThrustEqualsWeight) {
  const VehicleParams p = no_drag_iris();
  const double w_hover = std::sqrt(p.mass * kGravity / (4 * p.thrust_constant));
  VehicleSimulator sim(p, airborne_at(-10.0, w_hover), 0.0);
  double y[kStateSize];
  QuadrotorModel::pack(sim.state(), y);
  EXPECT_NEAR(sim.model().total_thrust(y), p.mass * kGravity, 1e-9);

  sim.set_command(MotorCommands{w_hover / p.max_rotor_speed, w_hover / p.max_rotor_speed,
                                w_hover / p.max_rotor_speed, w_hover / p.max_rotor_speed});
  sim.advance_to(2.0);
  // Equal hover thrust: no net force or torque, the vehicle hangs still for 2 s.
  EXPECT_NEAR(sim.state().position.z(), -10.0, 1e-6);
  EXPECT_LT(sim.state().velocity.norm(), 1e-6);
  EXPECT_LT(sim.state().angular_velocity.norm(), 1e-9);
  // The accelerometer of a hovering vehicle reads -g along body z.
  EXPECT_NEAR(sim.specific_force().z(), -kGravity, 1e-6);
}

TEST(Physics, FreeFallMatchesG) {
  VehicleSimulator sim(no_drag_iris(), airborne_at(-100.0, 0.0), 0.0);
  sim.advance_to(1.5);
  // z(t) = z0 + g t^2 / 2, v = g t; an accelerometer in free fall reads zero.
  EXPECT_NEAR(sim.state().position.z(), -100.0 + 0.5 * kGravity * 1.5 * 1.5, 1e-5);
  EXPECT_NEAR(sim.state().velocity.z(), kGravity * 1.5, 1e-5);
  EXPECT_LT(sim.specific_force().norm(), 1e-9);
}

TEST(Physics, KnownTorqueGivesExpectedAngularAcceleration) {
  const VehicleParams p = no_drag_iris();
  // Rotors 1 and 4 are on the right (+y): their extra thrust rolls the vehicle left.
  RigidBodyState s = airborne_at(-1000.0, 600.0);
  s.rotor_speed = {700.0, 600.0, 600.0, 700.0};
  VehicleSimulator sim(p, s, 0.0);
  sim.set_command({700.0 / p.max_rotor_speed, 600.0 / p.max_rotor_speed,
                   600.0 / p.max_rotor_speed, 700.0 / p.max_rotor_speed});
  const Eigen::Vector3d torque = sim.model().rotor_torque(s.rotor_speed.data());
  const double dT = p.thrust_constant * (700.0 * 700.0 - 600.0 * 600.0);
  // Roll torque from the right-side rotors: -(0.22 + 0.20) dT; pitch from arms
  // +0.13 dT - 0.13 dT = 0; yaw: rotor 1 CCW (+km), rotor 4 CW (-km): cancel.
  EXPECT_NEAR(torque.x(), -(0.22 + 0.20) * dT, 1e-12);
  EXPECT_NEAR(torque.y(), 0.0, 1e-12);
  EXPECT_NEAR(torque.z(), 0.0, 1e-12);
  sim.advance_to(0.1);
  const double alpha = torque.x() / p.inertia.x();
  EXPECT_NEAR(sim.state().angular_velocity.x(), alpha * 0.1, 1e-6 * std::abs(alpha));
  EXPECT_NEAR(sim.state().angular_velocity.y(), 0.0, 1e-9);
}

TEST(Physics, YawTorqueFromRotorDrag) {
  const VehicleParams p = no_drag_iris();
  RigidBodyState s = airborne_at(-1000.0, 600.0);
  s.rotor_speed = {700.0, 700.0, 600.0, 600.0};  // CCW rotors faster
  VehicleSimulator sim(p, s, 0.0);
  const Eigen::Vector3d torque = sim.model().rotor_torque(s.rotor_speed.data());
  const double dT = p.thrust_constant * (700.0 * 700.0 - 600.0 * 600.0);
  // CCW rotors react on the body with +z torque (FRD): nose turns right.
  EXPECT_NEAR(torque.z(), 2 * p.moment_constant * dT, 1e-12);
}

TEST(Physics, QuaternionStaysNormalisedOverLongRun) {
  RigidBodyState s = airborne_at(-1e6, 0.0);
  s.angular_velocity = {1.0, -2.0, 3.0};  // tumbling, torque-free
  VehicleSimulator sim(no_drag_iris(), s, 0.0);
  // 300 s of tumbling at 3.7 rad/s. The integrated |q| may wander at the
  // integrator's relative tolerance (1e-6) but must not drift away: never beyond
  // 10x the tolerance, early or late (without the norm term it grows steadily).
  double worst_early = 0, worst_late = 0;
  for (int k = 1; k <= 300; ++k) {
    sim.advance_to(k * 1.0);
    // state() normalises for the user; check the raw integrated vector.
    const double dev = std::abs(sim.raw_quaternion_norm() - 1.0);
    (k <= 100 ? worst_early : worst_late) = std::max(k <= 100 ? worst_early : worst_late, dev);
    EXPECT_NEAR(sim.state().attitude.norm(), 1.0, 1e-15);
  }
  EXPECT_LT(worst_early, 1e-5);
  EXPECT_LT(worst_late, 1e-5);
  // Torque-free rotation conserves the angular momentum magnitude.
  const VehicleParams p = no_drag_iris();
  const Eigen::Vector3d L0 = p.inertia.cwiseProduct(Eigen::Vector3d(1.0, -2.0, 3.0));
  const Eigen::Vector3d L = p.inertia.cwiseProduct(sim.state().angular_velocity);
  EXPECT_NEAR(L.norm(), L0.norm(), 1e-4 * L0.norm());
}

// The rotational drag torque -c w|w| slows a free spin about z as
// r(t) = r0 / (1 + c r0 t / Izz): the Iris's 6.4e-4 N m s^2 halves 25 rad/s
// in about 3.4 s.
TEST(Physics, AngularDragSlowsASpinByItsQuadraticLaw) {
  VehicleParams p = no_drag_iris();
  p.angular_drag = {0.0, 0.0, 6.4e-4};
  RigidBodyState s = airborne_at(-1e6, 0.0);
  const double r0 = 25.0;
  s.angular_velocity = {0.0, 0.0, r0};
  VehicleSimulator sim(p, s, 0.0);
  for (double t : {1.0, 2.0, 4.0}) {
    sim.advance_to(t);
    const double expected = r0 / (1.0 + p.angular_drag.z() * r0 * t / p.inertia.z());
    EXPECT_NEAR(sim.state().angular_velocity.z(), expected, 1e-4 * r0) << t;
  }
}

TEST(Physics, MotorLagMatchesTimeConstants) {
  const VehicleParams p = no_drag_iris();
  VehicleSimulator sim(p, airborne_at(-1e4, 0.0), 0.0);
  sim.set_command({0.5, 0.5, 0.5, 0.5});
  const double target = 0.5 * p.max_rotor_speed;
  sim.advance_to(p.motor_tau_up);
  // First order: 1 - e^-1 of the step after one time constant.
  EXPECT_NEAR(sim.state().rotor_speed[0], target * (1 - std::exp(-1.0)), 1e-3 * target);
  sim.advance_to(1.0);  // settle
  EXPECT_NEAR(sim.state().rotor_speed[0], target, 1e-3);
  sim.set_command({0.0, 0.0, 0.0, 0.0});
  sim.advance_to(1.0 + p.motor_tau_down);
  EXPECT_NEAR(sim.state().rotor_speed[0], target * std::exp(-1.0), 1e-3 * target);
}

TEST(Physics, CommandSaturatesAtMaxRotorSpeed) {
  const VehicleParams p = no_drag_iris();
  VehicleSimulator sim(p, airborne_at(-1e4, 0.0), 0.0);
  sim.set_command({3.0, 3.0, 3.0, 3.0});
  sim.advance_to(1.0);
  EXPECT_NEAR(sim.state().rotor_speed[0], p.max_rotor_speed, 1e-3);
}

TEST(Physics, RestsOnGroundWithoutThrust) {
  RigidBodyState s;  // landed at the origin
  VehicleSimulator sim(VehicleParams::iris(), s, 0.0);
  sim.set_command({0.3, 0.3, 0.3, 0.3});  // below hover: stays put
  sim.advance_to(2.0);
  EXPECT_EQ(sim.state().phase, Phase::kLanded);
  EXPECT_EQ(sim.state().position.z(), 0.0);
  EXPECT_NEAR(sim.specific_force().z(), -kGravity, 1e-12);
  EXPECT_TRUE(sim.take_events().empty());
}

TEST(Physics, LiftsOffWhenThrustExceedsWeight) {
  RigidBodyState s;
  VehicleSimulator sim(VehicleParams::iris(), s, 0.0);
  sim.set_command({0.8, 0.8, 0.8, 0.8});
  sim.advance_to(1.0);
  const auto events = sim.take_events();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, ContactEvent::Kind::kTookOff);
  EXPECT_EQ(sim.state().phase, Phase::kAirborne);
  EXPECT_LT(sim.state().position.z(), -0.1);
}

TEST(Physics, SoftTouchdownLandsHardImpactCrashes) {
  {
    VehicleSimulator sim(no_drag_iris(), airborne_at(-0.1, 0.0), 0.0);  // 10 cm drop: 1.4 m/s
    sim.advance_to(1.0);
    const auto events = sim.take_events();
    ASSERT_EQ(events.size(), 1u);
    EXPECT_EQ(events[0].kind, ContactEvent::Kind::kLanded);
    EXPECT_NEAR(events[0].impact_speed, std::sqrt(2 * kGravity * 0.1), 1e-4);
    EXPECT_EQ(sim.state().phase, Phase::kLanded);
    EXPECT_DOUBLE_EQ(sim.time(), 1.0);
  }
  {
    VehicleSimulator sim(no_drag_iris(), airborne_at(-2.0, 0.0), 0.0);  // 2 m drop: 6.3 m/s
    sim.advance_to(5.0);
    const auto events = sim.take_events();
    ASSERT_EQ(events.size(), 1u);
    EXPECT_EQ(events[0].kind, ContactEvent::Kind::kCrashed);
    EXPECT_NEAR(events[0].impact_speed, std::sqrt(2 * kGravity * 2.0), 1e-4);
    EXPECT_NEAR(events[0].t, std::sqrt(2 * 2.0 / kGravity), 1e-5);
    EXPECT_TRUE(sim.crashed());
  }
}

TEST(Imu, NoiseMatchesDensityAndIsDeterministic) {
  ImuParams params;
  params.gyro_random_walk = 0;
  params.accel_random_walk = 0;
  const double rate = 500.0;
  ImuModel a(params, rate, 42), b(params, rate, 42), c(params, rate, 43);
  const int n = 20000;
  double sum2 = 0;
  bool all_equal = true, differs = false;
  for (int i = 0; i < n; ++i) {
    const ImuReading ra = a.sample({0, 0, 0}, {0, 0, -kGravity});
    const ImuReading rb = b.sample({0, 0, 0}, {0, 0, -kGravity});
    const ImuReading rc = c.sample({0, 0, 0}, {0, 0, -kGravity});
    sum2 += ra.gyro.x() * ra.gyro.x();
    all_equal = all_equal && ra.gyro == rb.gyro && ra.specific_force == rb.specific_force;
    differs = differs || ra.gyro != rc.gyro;
  }
  const double expected = params.gyro_noise_density * std::sqrt(rate);
  EXPECT_NEAR(std::sqrt(sum2 / n), expected, 0.03 * expected);
  EXPECT_TRUE(all_equal);
  EXPECT_TRUE(differs);
}

TEST(Vehicle, ShippedIrisYamlEqualsBuiltInIris) {
  const VehicleParams y = load_vehicle("config/vehicles/iris.yaml");
  const VehicleParams d = VehicleParams::iris();
  EXPECT_EQ(y.mass, d.mass);
  EXPECT_EQ(y.inertia, d.inertia);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(y.rotors[i].position, d.rotors[i].position);
    EXPECT_EQ(y.rotors[i].direction, d.rotors[i].direction);
  }
  EXPECT_EQ(y.thrust_constant, d.thrust_constant);
  EXPECT_EQ(y.motor_tau_down, d.motor_tau_down);
  EXPECT_EQ(y.imu.accel_noise_density, d.imu.accel_noise_density);
}

}  // namespace
}  // namespace rotorguard::dynamics
