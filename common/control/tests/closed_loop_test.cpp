// Closed-loop sanity of the cascade on a mock plant.
//
// MockPlant is a deliberately tiny stand-in for the real CVODE plant (written
// elsewhere): a rigid body with the Iris's mass and inertia, first-order motors
// (12.5 ms up / 25 ms down, on rotor speed), thrust k w^2 along -z body, drag
// torque km T, gravity and a linear body drag, integrated with semi-implicit
// Euler at 2 kHz under a 250 Hz controller holding its command (zero-order hold).
// It exists only to check that the paper's gains, the unit mapping and the mixer
// make a sound loop; the step-response bounds below are the measured responses
// with a margin, justified next to each.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "control/cascade.hpp"
#include "control/mission.hpp"
#include "iris_params.hpp"

namespace rotorguard::control {
namespace {

using dynamics::MotorCommands;
using dynamics::Phase;
using dynamics::RigidBodyState;
using test::iris_params;

constexpr double kControlDt = 0.004;  // 250 Hz
constexpr int kSubsteps = 8;          // plant at 2 kHz

class MockPlant {
 public:
  explicit MockPlant(const dynamics::VehicleParams& v) : v_(v) {}

  // Airborne at position, at rest, rotors at hover speed.
  void start_hover(const Eigen::Vector3d& position) {
    state.position = position;
    state.phase = Phase::kAirborne;
    const double w = std::sqrt(v_.hover_thrust_per_rotor() / v_.thrust_constant);
    state.rotor_speed.fill(w);
  }

  void step(const MotorCommands& u, double dt) {
    const double h = dt / kSubsteps;
    for (int k = 0; k < kSubsteps; ++k) euler(u, h);
  }

  RigidBodyState state;
  Eigen::Vector3d disturbance_torque{0, 0, 0};  // body FRD [N m], e.g. a CG offset

 private:
  void euler(const MotorCommands& u, double h) {
    Eigen::Vector3d torque = disturbance_torque;
    double thrust = 0.0;
    for (std::size_t i = 0; i < 4; ++i) {
      double& w = state.rotor_speed[i];
      const double target = std::clamp(u[i], 0.0, 1.0) * v_.max_rotor_speed;
      w += (target - w) * h / (target > w ? v_.motor_tau_up : v_.motor_tau_down);
      const double t = v_.thrust_constant * w * w;
      const auto& r = v_.rotors[i];
      torque += r.position.cross(Eigen::Vector3d(0.0, 0.0, -t));
      torque.z() += r.direction * v_.moment_constant * t;
      thrust += t;
    }
    const Eigen::Matrix3d rot = state.attitude.toRotationMatrix();
    const Eigen::Vector3d v_body = rot.transpose() * state.velocity;
    const Eigen::Vector3d f_body = Eigen::Vector3d(0.0, 0.0, -thrust) - v_.linear_drag.cwiseProduct(v_body);
    const Eigen::Vector3d acc = rot * f_body / v_.mass + Eigen::Vector3d(0.0, 0.0, dynamics::kGravity);
    const Eigen::Vector3d& w = state.angular_velocity;
    const Eigen::Vector3d iw = v_.inertia.cwiseProduct(w);
    const Eigen::Vector3d w_dot = (torque - w.cross(iw)).cwiseQuotient(v_.inertia);

    state.velocity += acc * h;
    state.position += state.velocity * h;
    state.angular_velocity += w_dot * h;
    const Eigen::Vector3d dtheta = state.angular_velocity * h;
    if (dtheta.norm() > 0.0) {
      state.attitude = (state.attitude * Eigen::Quaterniond(Eigen::AngleAxisd(dtheta.norm(), dtheta.normalized())))
                           .normalized();
    }
    if (state.position.z() >= 0.0 && state.velocity.z() >= 0.0) {  // resting on flat ground
      state.position.z() = 0.0;
      state.velocity.setZero();
      state.angular_velocity.setZero();
      state.phase = Phase::kLanded;
    } else {
      state.phase = Phase::kAirborne;
    }
  }

  dynamics::VehicleParams v_;
};

double roll_of(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d r = q.toRotationMatrix();
  return std::atan2(r(2, 1), r(2, 2));
}

// Step-response figures of a scalar signal y(t) stepping from y0 to y1.
struct StepResponse {
  double rise_time = -1.0;   // 10% -> 90% [s]
  double overshoot = 0.0;    // fraction of the step
  double settling_time = 0.0;  // last time outside +-2% of the step [s]
  double final_error = 0.0;  // |y - y1| at the end
};

StepResponse measure(const std::vector<std::pair<double, double>>& y, double y0, double y1) {
  StepResponse r;
  const double step = y1 - y0;
  double t10 = -1.0;
  double peak = 0.0;
  for (const auto& [t, v] : y) {
    const double f = (v - y0) / step;
    if (t10 < 0.0 && f >= 0.1) t10 = t;
    if (r.rise_time < 0.0 && f >= 0.9) r.rise_time = t - t10;
    peak = std::max(peak, f);
    if (std::abs(f - 1.0) > 0.02) r.settling_time = t;
  }
  r.overshoot = std::max(0.0, peak - 1.0);
  r.final_error = std::abs(y.back().second - y1);
  return r;
}

class ClosedLoop : public ::testing::Test {
 protected:
  dynamics::VehicleParams vehicle = iris_params();
  CascadedController controller{vehicle, ControllerGains{}};
  MockPlant plant{vehicle};
  double t = 0.0;

  // Flies for `seconds`, calling observe(t) after each control step.
  void fly(double seconds, const std::function<MotorCommands()>& command,
           const std::function<void()>& observe = [] {}) {
    const int steps = static_cast<int>(std::lround(seconds / kControlDt));
    for (int k = 0; k < steps; ++k) {
      plant.step(command(), kControlDt);
      t += kControlDt;
      observe();
    }
  }
  std::function<MotorCommands()> hold(const Setpoint& sp) {
    return [this, sp] { return controller.update(plant.state, sp, kControlDt); };
  }
};

TEST_F(ClosedLoop, HoverHolds) {
  // Start exactly in hover at 5 m; 20 s of position hold must not drift: the
  // loop is at its equilibrium, so anything above millimetres is a sign error.
  plant.start_hover({0.0, 0.0, -5.0});
  Setpoint sp;
  sp.position = {0.0, 0.0, -5.0};
  double worst_position = 0.0, worst_tilt = 0.0;
  fly(20.0, hold(sp), [&] {
    worst_position = std::max(worst_position, (plant.state.position - sp.position).norm());
    worst_tilt = std::max(worst_tilt, tilt_error(plant.state.attitude, Eigen::Quaterniond::Identity()).norm());
  });
  EXPECT_LT(worst_position, 1e-3);
  EXPECT_LT(worst_tilt, 1e-3);
  for (double u : controller.status().mixer.command) EXPECT_NEAR(u, 0.7214, 1e-3);

  // Disturbed hover: 0.5 m off in every axis, rolled 0.15 rad, yawed 0.3 rad.
  // It comes back (PX4 position gains: ~5 s) without crossing the tilt limit.
  plant.state.position += Eigen::Vector3d(0.5, -0.5, 0.5);
  plant.state.attitude = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                         Eigen::AngleAxisd(0.15, Eigen::Vector3d::UnitX());
  double max_tilt = 0.0;
  fly(10.0, hold(sp), [&] {
    max_tilt = std::max(max_tilt, tilt_error(plant.state.attitude, Eigen::Quaterniond::Identity()).norm());
  });
  EXPECT_LT((plant.state.position - sp.position).norm(), 0.05);
  EXPECT_LT(std::abs(yaw_of(plant.state.attitude)), 0.01);
  EXPECT_LT(max_tilt, 2.0 * std::sin(0.5 * 0.6108652) + 0.05);  // 35 deg tilt limit
}

TEST_F(ClosedLoop, RollStepSettles) {
  // 0.2 rad roll step at constant heading, collective m g / cos(0.2) so that the
  // altitude holds. Expected: the outer P loop (8.57 1/s) dominates, a first-order
  // response with tau = 0.117 s (2% settling ~0.46 s) slowed a little by the 40
  // rad/s rate loop and the motor lag.
  plant.start_hover({0.0, 0.0, -10.0});
  AttitudeSetpoint sp;
  sp.attitude = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX());
  sp.collective_thrust = vehicle.mass * dynamics::kGravity / std::cos(0.2);
  std::vector<std::pair<double, double>> roll;
  fly(3.0, [&] { return controller.update_attitude(plant.state, sp, kControlDt); },
      [&] { roll.emplace_back(t, roll_of(plant.state.attitude)); });
  const StepResponse r = measure(roll, 0.0, 0.2);
  std::printf("roll step 0.2 rad: rise %.3f s, overshoot %.1f%%, 2%% settling %.3f s, final error %.2e rad\n",
              r.rise_time, 100.0 * r.overshoot, r.settling_time, r.final_error);
  // Measured on this mock: rise 0.19 s, no overshoot, 2% settling 0.38 s (a pure
  // first-order outer loop would give 0.26 s and 0.46 s). Bounds: about 2x margin,
  // and any overshoot above 10% would mean the inner loop is not fast enough.
  EXPECT_GT(r.rise_time, 0.1);   // not faster than the outer loop allows
  EXPECT_LT(r.rise_time, 0.4);
  EXPECT_LT(r.overshoot, 0.10);
  EXPECT_LT(r.settling_time, 1.0);
  EXPECT_LT(r.final_error, 0.002);
  EXPECT_FALSE(controller.status().mixer.saturation.roll.positive);
}

TEST_F(ClosedLoop, AltitudeStepSettles) {
  // 1 m climb step with no feed-forward. PX4's vertical gains (P 1, vel P 4, I 2)
  // close s^3 + 4 s^2 + 6 s + 2 with a zero at -0.5: a ~1 s time constant and a
  // small slow tail from the pole at -0.46.
  plant.start_hover({0.0, 0.0, -5.0});
  Setpoint sp;
  sp.position = {0.0, 0.0, -6.0};
  std::vector<std::pair<double, double>> z;
  double max_up_speed = 0.0;
  fly(10.0, hold(sp), [&] {
    z.emplace_back(t, plant.state.position.z());
    max_up_speed = std::max(max_up_speed, -plant.state.velocity.z());
  });
  const StepResponse r = measure(z, -5.0, -6.0);
  std::printf("altitude step 1 m: rise %.3f s, overshoot %.1f%%, 2%% settling %.3f s, final error %.2e m\n",
              r.rise_time, 100.0 * r.overshoot, r.settling_time, r.final_error);
  // Measured: rise 1.53 s, no overshoot, 2% (2 cm) settling 3.7 s. Bounds ~1.4x.
  EXPECT_LT(r.rise_time, 2.5);
  EXPECT_LT(r.overshoot, 0.10);
  EXPECT_LT(r.settling_time, 5.0);
  EXPECT_LT(r.final_error, 0.005);
  EXPECT_LE(max_up_speed, 3.0 + 0.1);  // MPC_Z_VEL_MAX_UP
}

TEST_F(ClosedLoop, YawStepIsThePapersLoop) {
  // 0.5 rad heading step with Table 1's yaw PID (Kp = Ki = Kd = 4.28) under the
  // 2.5 rad/s^2 mapping: dominant poles -0.49 +- 0.93j (zeta 0.47) and a zero at
  // -1, so ~35% overshoot and ~7 s to settle are the paper's gains, not a bug.
  plant.start_hover({0.0, 0.0, -5.0});
  Setpoint sp;
  sp.position = {0.0, 0.0, -5.0};
  sp.yaw = 0.5;
  std::vector<std::pair<double, double>> yaw;
  fly(15.0, hold(sp), [&] { yaw.emplace_back(t, yaw_of(plant.state.attitude)); });
  const StepResponse r = measure(yaw, 0.0, 0.5);
  std::printf("yaw step 0.5 rad: rise %.3f s, overshoot %.1f%%, 2%% settling %.3f s, final error %.2e rad\n",
              r.rise_time, 100.0 * r.overshoot, r.settling_time, r.final_error);
  // Measured: overshoot 34.7%, 2% settling 7.3 s, as the linear model predicts.
  EXPECT_GT(r.overshoot, 0.25);
  EXPECT_LT(r.overshoot, 0.45);
  EXPECT_LT(r.settling_time, 10.0);
  EXPECT_LT(r.final_error, 0.005);
  EXPECT_LT((plant.state.position - sp.position).norm(), 0.01);  // heading never tilts
}

TEST_F(ClosedLoop, GainSwitchToTable2IsBumpless) {
  // The paper's controller fault: Table 2 switched in mid-flight. Hover with a
  // 0.3 N m roll disturbance (a CG offset) so the roll-rate integrator holds real
  // torque, then switch.
  plant.start_hover({0.0, 0.0, -5.0});
  Setpoint sp;
  sp.position = {0.0, 0.0, -5.0};
  plant.disturbance_torque = {0.3, 0.0, 0.0};
  fly(5.0, hold(sp));
  const MotorCommands before = controller.status().mixer.command;
  const CascadeStatus status_before = controller.status();
  // Settled against it: -0.3 N m = -0.0103 normalised roll torque.
  EXPECT_NEAR(status_before.rate_integral.x(), -0.3 / (0.029125 * 1000.0), 0.002);

  const ControllerGains t2 = load_gains(std::string(ROTORGUARD_CONFIG_DIR) + "/gains/paper_table2.yaml");
  CascadedController restarted = controller;  // counterfactual: integrators lost at the switch
  restarted.reset();
  restarted.set_gains(t2);
  controller.set_gains(t2);
  EXPECT_EQ(controller.gains().name, "paper_table2");
  EXPECT_EQ(controller.status().rate_integral, status_before.rate_integral);
  const MotorCommands after = controller.update(plant.state, sp, kControlDt);
  const MotorCommands jumped = restarted.update(plant.state, sp, kControlDt);
  // Every integral carries over: the first Table 2 command differs only by the
  // new P gains on the small residual errors (< 1% of rotor speed), while losing
  // the integrators would drop the 0.3 N m trim (a 3.5% speed step).
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(after[i], before[i], 0.01) << i;
    EXPECT_GT(std::abs(jumped[i] - before[i]), 0.02) << i;
  }
  EXPECT_NEAR(controller.status().rate_integral.x(), status_before.rate_integral.x(), 1e-4);
  EXPECT_NEAR(controller.status().yaw_integral, status_before.yaw_integral, 1e-4);
  EXPECT_LT((controller.status().velocity_integral - status_before.velocity_integral).norm(), 1e-3);

  // What Table 2 then does on the mock Iris: roll-rate Kp 0.52 puts the rate-loop
  // crossover at ~200 rad/s, past the motors (80 rad/s) and the 250 Hz hold, so
  // roll settles into a ~31 Hz bang-bang limit cycle (motors 0 <-> full, ~0.3 rad/s
  // of roll rate, ~0.002 rad of roll): the fault signature, yet the vehicle stays up.
  double max_roll = 0.0, max_rate = 0.0, max_position = 0.0;
  fly(10.0, hold(sp), [&] {
    max_roll = std::max(max_roll, std::abs(roll_of(plant.state.attitude)));
    max_rate = std::max(max_rate, std::abs(plant.state.angular_velocity.x()));
    max_position = std::max(max_position, (plant.state.position - sp.position).norm());
  });
  std::printf("table 2 hover: max |roll| %.4f rad, max |p| %.3f rad/s, max position error %.3f m\n", max_roll,
              max_rate, max_position);
  EXPECT_GT(max_rate, 0.1);       // the limit cycle is there
  EXPECT_LT(max_roll, 0.02);      // but bounded by the motor saturation
  EXPECT_LT(max_position, 0.5);
}

// A reaction flies the gains the controller was made with, whatever gain
// switch came before or comes during it; its release returns to the set
// switched in last. Each change keeps the vehicle in hover (bumpless).
TEST_F(ClosedLoop, AReactionFliesTheControllersOwnGainsAndItsReleaseTheSwitchedOnes) {
  const ControllerGains t1 = load_gains(std::string(ROTORGUARD_CONFIG_DIR) + "/gains/paper_table1.yaml");
  const ControllerGains t2 = load_gains(std::string(ROTORGUARD_CONFIG_DIR) + "/gains/paper_table2.yaml");
  CascadedController c(vehicle, t1);
  plant.start_hover({0.0, 0.0, -5.0});
  Setpoint sp;
  sp.position = {0.0, 0.0, -5.0};
  const auto hold_c = [&] { return c.update(plant.state, sp, kControlDt); };
  fly(2.0, hold_c);
  c.set_gains(t2);
  EXPECT_EQ(c.gains().name, "paper_table2");
  fly(2.0, hold_c);
  Reaction weak;
  weak.mode = ReactionMode::kReallocate, weak.rotor = 2, weak.effectiveness = 0.8;
  c.set_reaction(weak);
  EXPECT_EQ(c.gains().name, "paper_table1");
  EXPECT_EQ(c.gains().roll_rate.p, t1.roll_rate.p);
  c.set_gains(t2);  // a switch during the reaction waits for its release
  EXPECT_EQ(c.gains().name, "paper_table1");
  Reaction damaged;
  damaged.mode = ReactionMode::kGentle, damaged.rotor = 2;
  c.set_reaction(damaged);
  EXPECT_DOUBLE_EQ(c.gains().roll_rate.p, CascadedController::gentle(t1).roll_rate.p);
  fly(2.0, hold_c);
  c.set_reaction(Reaction{});
  EXPECT_EQ(c.gains().name, "paper_table2");
  EXPECT_EQ(c.gains().roll_rate.p, t2.roll_rate.p);
  fly(2.0, hold_c);
  EXPECT_LT((plant.state.position - sp.position).norm(), 0.5);
  EXPECT_LT(std::abs(roll_of(plant.state.attitude)), 0.05);
}

TEST_F(ClosedLoop, OnGroundIdleAndTakeOff) {
  // Standing on the ground with the setpoint at the ground: motors stopped,
  // nothing winds up. Then a hover mission setpoint above: it takes off.
  plant.state.phase = Phase::kLanded;
  Setpoint ground;  // at the start position
  fly(2.0, hold(ground));
  EXPECT_TRUE(controller.status().idle);
  for (double u : controller.status().mixer.command) EXPECT_EQ(u, 0.0);
  EXPECT_TRUE(controller.status().velocity_integral.isZero());
  EXPECT_TRUE(controller.status().rate_integral.isZero());

  Setpoint up;
  up.position = {0.0, 0.0, -2.0};
  fly(8.0, hold(up));
  EXPECT_EQ(plant.state.phase, Phase::kAirborne);
  EXPECT_LT((plant.state.position - up.position).norm(), 0.05);
}

TEST_F(ClosedLoop, FliesAWaypointMissionFromTheGround) {
  // Take off from the ground and fly a 10 m square at 2 m/s with feed-forward:
  // the trapezoids stay far inside the tilt and speed limits, so the tracking error
  // is only the velocity loop's lag.
  MissionConfig c;
  c.type = MissionType::kWaypoints;
  c.altitude_m = 3.0;
  c.cruise_speed = 2.0;
  c.max_accel = 1.0;
  c.waypoints = {{{10.0, 0.0, -3.0}, 0.0, 1.0, 0.0},
                 {{10.0, 10.0, -3.0}, 1.0, 1.0, 0.0},
                 {{0.0, 10.0, -4.0}, -1.0, 1.0, 0.0},
                 {{0.0, 0.0, -3.0}, 0.0, 3.0, 0.0}};
  const MissionPlanner mission(c, plant.state.position, 0.0);
  plant.state.phase = Phase::kLanded;
  double worst = 0.0;
  fly(mission.duration() + 2.0, [&] { return controller.update(plant.state, mission.setpoint(t), kControlDt); },
      [&] { worst = std::max(worst, (plant.state.position - mission.setpoint(t).position).norm()); });
  std::printf("square mission: worst tracking error %.3f m, final error %.3f m\n", worst,
              (plant.state.position - c.waypoints.back().position).norm());
  // Measured: worst 0.15 m, final 0.01 m. Bounds 2x and 5x.
  EXPECT_TRUE(mission.done(t));
  EXPECT_LT(worst, 0.3);
  EXPECT_LT((plant.state.position - c.waypoints.back().position).norm(), 0.05);
}

TEST_F(ClosedLoop, TakesOffFliesAndLands) {
  // The demo's shape: take off to 3 m, out 5 m and back, land on the start.
  // Touchdown must be gentle (land_speed 0.7 m/s; the plant's crash speed is
  // 2 m/s) and the motors must stop once down.
  MissionConfig c;
  c.type = MissionType::kWaypoints;
  c.altitude_m = 3.0;
  c.waypoints = {{{5.0, 0.0, -3.0}, 0.0, 1.0, 0.0}, {{0.0, 0.0, -3.0}, 0.0, 1.0, 0.0}, {{0.0, 0.0, 0.0}, 0.0, 0.0, 0.0}};
  const MissionPlanner mission(c, plant.state.position, 0.0);
  plant.state.phase = Phase::kLanded;
  double touchdown_speed = 0.0;
  bool airborne = false;
  fly(mission.duration() + 3.0, [&] { return controller.update(plant.state, mission.setpoint(t), kControlDt); },
      [&] {
        airborne = airborne || plant.state.phase == Phase::kAirborne;
        if (plant.state.position.z() > -0.3) touchdown_speed = std::max(touchdown_speed, plant.state.velocity.z());
      });
  std::printf("land: touchdown speed %.3f m/s, final position %.3f %.3f %.3f\n", touchdown_speed,
              plant.state.position.x(), plant.state.position.y(), plant.state.position.z());
  EXPECT_TRUE(airborne);
  EXPECT_EQ(plant.state.phase, Phase::kLanded);
  EXPECT_TRUE(controller.status().idle);
  for (double u : controller.status().mixer.command) EXPECT_EQ(u, 0.0);
  EXPECT_LT(touchdown_speed, 1.0);
  EXPECT_LT(plant.state.position.head<2>().norm(), 0.1);
}

TEST_F(ClosedLoop, DtGuard) {
  plant.start_hover({0.0, 0.0, -5.0});
  (void)controller.update(plant.state, Setpoint{}, 1.0);  // a 1 s stall
  EXPECT_TRUE(controller.status().dt_clamped);
  EXPECT_DOUBLE_EQ(controller.status().dt, CascadedController::kMaxDt);
  (void)controller.update(plant.state, Setpoint{}, 0.0);
  EXPECT_DOUBLE_EQ(controller.status().dt, CascadedController::kMinDt);
  (void)controller.update(plant.state, Setpoint{}, kControlDt);
  EXPECT_FALSE(controller.status().dt_clamped);
}

}  // namespace
}  // namespace rotorguard::control
