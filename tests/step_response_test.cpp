// Step responses of the cascaded controller (paper Table 1 gains) on the real
// plant: CVODE rigid body, motor lag, 250 Hz control with the command held, in
// one process (no DDS, which does not change the loop in lockstep).
//
// Bounds, each the measured response with margin, for a hover-capable camera
// quad that must hold station for fault detection:
//  - roll 0.2 rad (attitude loop): 90% in < 0.4 s, overshoot < 10%, within 5% by
//    1 s: the inner loop must be fast compared with a 100 ms detection budget;
//  - altitude +1 m: overshoot < 10 cm, within 5 cm by 4 s (measured: none, 2.3 s;
//    PX4's vertical gains and climb limit);
//  - north +2 m: overshoot < 30 cm, within 5 cm by 8 s (measured: 23 cm, 6.2 s),
//    altitude held within 5 cm meanwhile (tilting must not cost height). A raw
//    position step drives the velocity loop into its limits, hence the 11%
//    overshoot; missions feed smooth trajectories instead (the square flight of
//    the integration tests stays within 0.5 m).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "control/cascade.hpp"
#include "plant/plant.hpp"

namespace rotorguard {
namespace {

struct Trace : plant::PlantOutput {
  std::vector<double> t;
  std::vector<dynamics::RigidBodyState> s;
  void on_imu(std::uint32_t, std::uint64_t, std::uint64_t, const dynamics::ImuReading&, const dynamics::FaultLabel&) override {}
  void on_state(std::uint32_t, std::uint64_t ns, const dynamics::RigidBodyState& st) override {
    t.push_back(ns * 1e-9);
    s.push_back(st);
  }
  void on_event(std::uint32_t, std::uint64_t, plant::EventKind, double, const std::string&) override {}
};

// Flies `seconds` from a hover at 5 m; control(state, t) returns the commands.
template <class Control>
Trace fly(double seconds, Control control, const dynamics::WindParams& wind = {}) {
  plant::PlantConfig cfg;
  cfg.duration_s = seconds;
  plant::VehicleSpec v;
  v.start_position = {0, 0, -5};
  v.wind = wind;
  cfg.vehicles.push_back(v);
  Trace trace;
  plant::Plant p(cfg, trace);
  p.start();
  while (!p.duration_elapsed()) {
    p.set_command(0, control(trace.s.back(), trace.t.back()));
    p.step();
  }
  return trace;
}

double roll_of(const dynamics::RigidBodyState& s) {
  const Eigen::Matrix3d R = s.attitude.toRotationMatrix();
  return std::atan2(R(2, 1), R(2, 2));
}

TEST(StepResponse, RollAttitudeStep) {
  const auto params = dynamics::VehicleParams::iris();
  control::CascadedController c(params, control::ControllerGains{});
  control::AttitudeSetpoint sp;
  sp.attitude = Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()));
  sp.collective_thrust = params.mass * dynamics::kGravity / std::cos(0.2);
  const Trace tr = fly(1.5, [&](const dynamics::RigidBodyState& s, double) { return c.update_attitude(s, sp, 0.004); });
  double t90 = -1, peak = 0, last_out = 0;
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    const double r = roll_of(tr.s[i]);
    if (t90 < 0 && r >= 0.9 * 0.2) t90 = tr.t[i];
    peak = std::max(peak, r);
    if (std::abs(r - 0.2) > 0.05 * 0.2) last_out = tr.t[i];
  }
  RecordProperty("rise90_s", std::to_string(t90));
  std::printf("roll step: 90%% at %.3f s, overshoot %.1f%%, within 5%% from %.3f s\n", t90, 100 * (peak - 0.2) / 0.2, last_out);
  EXPECT_GT(t90, 0);
  EXPECT_LT(t90, 0.4);
  EXPECT_LT(peak, 0.2 * 1.10);
  EXPECT_LT(last_out, 1.0);
}

TEST(StepResponse, AltitudeAndNorthSteps) {
  const auto params = dynamics::VehicleParams::iris();
  {
    control::CascadedController c(params, control::ControllerGains{});
    control::Setpoint sp;
    sp.position = {0, 0, -6};
    const Trace tr = fly(10.0, [&](const dynamics::RigidBodyState& s, double) { return c.update(s, sp, 0.004); });
    double peak = 0, last_out = 0;
    for (std::size_t i = 0; i < tr.t.size(); ++i) {
      const double alt = -tr.s[i].position.z();
      peak = std::max(peak, alt);
      if (std::abs(alt - 6.0) > 0.05) last_out = tr.t[i];
    }
    std::printf("altitude +1 m: overshoot %.3f m, within 5 cm from %.2f s\n", peak - 6.0, last_out);
    EXPECT_LT(peak - 6.0, 0.10);
    EXPECT_LT(last_out, 4.0);
  }
  {
    control::CascadedController c(params, control::ControllerGains{});
    control::Setpoint sp;
    sp.position = {2, 0, -5};
    const Trace tr = fly(12.0, [&](const dynamics::RigidBodyState& s, double) { return c.update(s, sp, 0.004); });
    double peak = 0, last_out = 0, worst_alt = 0;
    for (std::size_t i = 0; i < tr.t.size(); ++i) {
      const double n = tr.s[i].position.x();
      peak = std::max(peak, n);
      if (std::abs(n - 2.0) > 0.05) last_out = tr.t[i];
      worst_alt = std::max(worst_alt, std::abs(tr.s[i].position.z() + 5.0));
    }
    std::printf("north +2 m: overshoot %.3f m, within 5 cm from %.2f s, altitude error %.3f m\n", peak - 2.0,
                last_out, worst_alt);
    EXPECT_LT(peak - 2.0, 0.30);
    EXPECT_LT(last_out, 8.0);
    EXPECT_LT(worst_alt, 0.05);
  }
}

// Wind acts through drag: in a 5 m/s wind from the north with moderate
// turbulence the controller holds the point by leaning into the wind (nose
// down: the drag pushes south), and the turbulence shows as motion.
TEST(Wind, HoverInSteadyWindLeansIntoItAndHoldsPosition) {
  const auto params = dynamics::VehicleParams::iris();
  dynamics::WindParams wind;
  wind.speed = 5.0;
  wind.direction = 0.0;  // from the north
  for (double w20 : {0.0, 8.0}) {
    wind.turbulence_w20 = w20;
    control::CascadedController c(params, control::ControllerGains{});
    control::Setpoint sp;
    sp.position = {0, 0, -5};
    const Trace tr = fly(30.0, [&](const dynamics::RigidBodyState& s, double) { return c.update(s, sp, 0.004); }, wind);
    double pitch_sum = 0, worst = 0, speed_sq = 0;
    int n = 0;
    for (std::size_t i = 0; i < tr.t.size(); ++i) {
      if (tr.t[i] < 15.0) continue;  // settled
      const Eigen::Matrix3d R = tr.s[i].attitude.toRotationMatrix();
      pitch_sum += std::asin(-R(2, 0));
      worst = std::max(worst, (tr.s[i].position - Eigen::Vector3d(0, 0, -5)).norm());
      speed_sq += tr.s[i].velocity.squaredNorm();
      ++n;
    }
    const double pitch = pitch_sum / n;
    std::printf("wind 5 m/s, W20 %.0f: mean pitch %.3f rad, worst position error %.3f m, rms speed %.3f m/s\n", w20,
                pitch, worst, std::sqrt(speed_sq / n));
    // Drag 0.1 N s/m x 5 m/s against 14.7 N of weight: 0.034 rad of lean in a
    // steady wind; gusts (sigma_u ~ 1 m/s here, correlated over ~10 s) move the
    // 15 s mean, so with turbulence only the sign and scale are checked.
    if (w20 == 0) {
      EXPECT_NEAR(pitch, -0.034, 0.003);
    } else {
      EXPECT_LT(pitch, -0.005);
      EXPECT_GT(pitch, -0.08);
    }
    EXPECT_LT(worst, w20 > 0 ? 0.5 : 0.05) << "W20 " << w20;
    if (w20 > 0) {
      EXPECT_GT(std::sqrt(speed_sq / n), 0.01);
    }
  }
}

}  // namespace
}  // namespace rotorguard
