// The plant with an autopilot IMU pipeline (dynamics/imu_pipeline.hpp): an
// Iris hovering at 5 m on the cascaded controller, in one process, its IMU
// stream as PX4's sensor_combined and ArduPilot's AP_DDS topic would carry
// it. What a detector reading those streams relies on: the rate and stamps,
// the labels on the same stamps, gravity where it belongs, the motor lines
// through or out of the pipeline's filters, and the same stream for a seed.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

#include "config/schema.hpp"
#include "control/cascade.hpp"
#include "plant/plant.hpp"

namespace rotorguard {
namespace {

struct Stream : plant::PlantOutput {
  std::vector<std::uint64_t> stamp;
  std::vector<dynamics::ImuReading> imu;
  std::vector<dynamics::FaultLabel> label;
  dynamics::RigidBodyState last;
  void on_imu(std::uint32_t, std::uint64_t ns, std::uint64_t, const dynamics::ImuReading& r,
              const dynamics::FaultLabel& l) override {
    stamp.push_back(ns);
    imu.push_back(r);
    label.push_back(l);
  }
  void on_state(std::uint32_t, std::uint64_t, const dynamics::RigidBodyState& s) override { last = s; }
  void on_event(std::uint32_t, std::uint64_t, plant::EventKind, double, const std::string&) override {}
};

// `seconds` of hover at 5 m through `profile` (config/imu/; empty: point
// sampling at 500 Hz), rotor 2 failing at `failure_s` if > 0.
Stream hover(const std::string& profile, double seconds, double failure_s = 0) {
  plant::PlantConfig cfg;
  cfg.duration_s = seconds;
  plant::VehicleSpec v;
  v.start_position = {0, 0, -5};
  if (!profile.empty()) {
    v.params.imu_pipeline = dynamics::load_imu_pipeline("config/imu/" + profile + ".yaml");
    cfg.imu_rate_hz = v.params.imu_pipeline->output_rate_hz;
  }
  if (failure_s > 0) {
    dynamics::RotorFault f;
    f.condition = dynamics::FaultCondition::kFailure;
    f.rotor = 2;
    f.severity = 1.0;
    f.onset_s = failure_s;
    v.faults.push_back(f);
  }
  cfg.vehicles.push_back(v);
  Stream out;
  plant::Plant p(cfg, out);
  control::CascadedController c(v.params, control::ControllerGains{});
  control::Setpoint sp;
  sp.position = {0, 0, -5};
  p.start();
  while (!p.duration_elapsed()) {
    if (p.flying(0)) p.set_command(0, c.update(out.last, sp, 0.004));
    p.step();
  }
  return out;
}

// RMS of the sample-to-sample change of the gyro's z axis over the second half:
// the motor lines' share of the stream (hover itself changes slowly).
double gyro_roughness(const Stream& s) {
  double sq = 0;
  std::size_t n = 0;
  for (std::size_t i = s.imu.size() / 2 + 1; i < s.imu.size(); ++i, ++n) {
    const double d = s.imu[i].gyro.z() - s.imu[i - 1].gyro.z();
    sq += d * d;
  }
  return std::sqrt(sq / static_cast<double>(n));
}

TEST(ImuPipelineFlight, Px4StreamIs250HzWithGravityAndLabelsOnItsStamps) {
  const Stream s = hover("px4", 4.0, 3.0);
  ASSERT_NEAR(static_cast<double>(s.stamp.size()), 4.0 * 250, 1);
  for (std::size_t i = 1; i < s.stamp.size(); ++i) {
    ASSERT_GT(s.stamp[i], s.stamp[i - 1]);
    const std::uint64_t nominal = (i + 1) * 4'000'000u;
    ASSERT_LE(s.stamp[i], nominal);            // the integration's end,
    ASSERT_GE(s.stamp[i], nominal - 50'000u);  // up to 50 us early (driver jitter)
  }
  // In hover the accelerometer reads -g along body z (FRD).
  double fz = 0;
  for (std::size_t i = 250; i < 500; ++i) fz += s.imu[i].specific_force.z() / 250;
  EXPECT_NEAR(fz, -dynamics::kGravity, 0.1);
  // The label of a sample is the fault active at its stamp.
  for (std::size_t i = 0; i < s.stamp.size(); ++i) {
    const bool after = s.stamp[i] >= 3'000'000'000u;
    ASSERT_EQ(s.label[i].condition, after ? dynamics::FaultCondition::kFailure : dynamics::FaultCondition::kHover) << i;
  }
}

TEST(ImuPipelineFlight, ArduPilotLowPassTakesTheMotorLinesOutThatPx4Keeps) {
  const double ideal = gyro_roughness(hover("", 3.0));
  const double px4 = gyro_roughness(hover("px4", 3.0));
  const double ardupilot = gyro_roughness(hover("ardupilot", 3.0));
  std::printf("gyro z sample-to-sample RMS in hover: ideal 500 Hz %.4f, px4 %.4f, ardupilot %.4f rad/s\n", ideal, px4,
              ardupilot);
  RecordProperty("px4_roughness", std::to_string(px4));
  RecordProperty("ardupilot_roughness", std::to_string(ardupilot));
  EXPECT_LT(ardupilot, 0.2 * px4);  // 20 Hz second order: the 126 Hz lines at 2.5%
  EXPECT_GT(px4, 0.2 * ideal);      // a 4-sample boxcar passes them attenuated
}

TEST(ImuPipelineFlight, TheSameSeedFliesTheSameStream) {
  const Stream a = hover("px4-100", 2.0), b = hover("px4-100", 2.0);
  ASSERT_EQ(a.stamp, b.stamp);
  for (std::size_t i = 0; i < a.imu.size(); ++i) {
    ASSERT_EQ(a.imu[i].gyro, b.imu[i].gyro);
    ASSERT_EQ(a.imu[i].specific_force, b.imu[i].specific_force);
  }
}

TEST(ImuPipelineFlight, APlantWhoseImuRateIsNotThePipelinesIsRefused) {
  const std::string path = ::testing::TempDir() + "/pipeline_plant.yaml";
  std::ofstream(path) << "imu_rate: 500.0\n"
                         "imu_pipeline: " << std::filesystem::absolute("config/imu/px4.yaml").string() << "\n"
                         "vehicles:\n  - model: " << std::filesystem::absolute("config/vehicles/iris.yaml").string()
                      << "\n";
  try {
    plant::load_plant_config(path);
    FAIL() << "accepted imu_rate 500 with a 250 Hz pipeline";
  } catch (const config::ConfigError& e) {
    EXPECT_EQ(e.line(), 1);
    EXPECT_EQ(e.key(), "imu_rate");
    EXPECT_NE(std::string(e.what()).find("outputs 250 Hz"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rotorguard
