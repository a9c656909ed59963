// Other systems' IMU samples without DDS: frames, units, clocks and clipping
// flags as the engine gets them; namespaces to vehicle ids; the rate measured
// from stamps; the shipped model chosen for it.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "inference/foreign.hpp"

namespace rotorguard::inference {
namespace {

constexpr double kPi = 3.14159265358979323846;

// R v for the rotation by `angle` about the unit axis n (Rodrigues): the
// frame change is checked against this, not against the code's own signs.
void rotate(const double n[3], double angle, const double v[3], double out[3]) {
  const double c = std::cos(angle), s = std::sin(angle);
  const double dot = n[0] * v[0] + n[1] * v[1] + n[2] * v[2];
  const double cross[3] = {n[1] * v[2] - n[2] * v[1], n[2] * v[0] - n[0] * v[2], n[0] * v[1] - n[1] * v[0]};
  for (int i = 0; i < 3; ++i) out[i] = v[i] * c + cross[i] * s + n[i] * dot * (1 - c);
}

// FLU and FRD share x forward; FRD's y (right) and z (down) are FLU's y and z
// turned half a turn about x. So a vector's FRD components are its FLU ones
// rotated by -pi about x (the inverse of the frame's rotation; for pi the
// same). Checked on the vectors whose physical meaning is known.
TEST(Foreign, FluToFrdIsHalfATurnAboutX) {
  const double x_axis[3] = {1, 0, 0};
  const std::vector<std::array<double, 3>> vectors = {
      {0, 0, 1.5},      // yaw to the left, counter-clockwise seen from above: +z up in FLU
      {0, -0.7, 0},     // nose up: about y (left), the right-hand rule turns z (up) towards -x: -y in FLU
      {0.3, 0, 0},      // roll to the right (right side down): +x in both
      {0, 0, 9.80665},  // an accelerometer at rest: +g on z up
      {0.1, -0.2, 0.3}};
  for (const auto& v : vectors) {
    double expected[3], got[3];
    rotate(x_axis, -kPi, v.data(), expected);
    flu_to_frd(v.data(), got);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(got[i], expected[i], 1e-12) << "component " << i;
  }
  // What the physics says in FRD (PX4's convention): a left yaw is a negative
  // yaw rate, nose up a positive pitch rate, at rest z reads -g.
  double out[3];
  const double left_yaw[3] = {0, 0, 1.5}, nose_up[3] = {0, -0.7, 0}, rest[3] = {0, 0, 9.80665};
  flu_to_frd(left_yaw, out);
  EXPECT_LT(out[2], 0);
  flu_to_frd(nose_up, out);
  EXPECT_GT(out[1], 0);
  flu_to_frd(rest, out);
  EXPECT_NEAR(out[2], -9.80665, 1e-12);
}

TEST(Foreign, TheRosFrameComesFromTheFrameId) {
  EXPECT_EQ(frame_of("base_link"), BodyFrame::kFlu);
  EXPECT_EQ(frame_of(""), BodyFrame::kFlu);
  EXPECT_EQ(frame_of("base_link_ned"), BodyFrame::kFrd);  // AP_DDS's IMU
  EXPECT_EQ(frame_of("base_link_frd"), BodyFrame::kFrd);
  RosImu ned;
  ned.frame = BodyFrame::kFrd;
  ned.angular_velocity[2] = 0.5;
  ned.linear_acceleration[2] = -9.8;
  ImuIn in;
  to_imu(ned, in);
  EXPECT_EQ(in.gyro[2], 0.5);   // already FRD: as it is
  EXPECT_EQ(in.force[2], -9.8);
}

TEST(Foreign, RosImuStampsAndFluValues) {
  RosImu m;
  m.sec = 1'767'225'600;  // 2026-01-01 UTC
  m.nanosec = 123'456'789;
  m.angular_velocity[0] = 0.1, m.angular_velocity[1] = 0.2, m.angular_velocity[2] = 0.3;
  m.linear_acceleration[0] = 1, m.linear_acceleration[1] = 2, m.linear_acceleration[2] = 9.81;
  ImuIn in;
  to_imu(m, in);
  EXPECT_EQ(in.stamp_ns, 1'767'225'600'123'456'789ull);
  EXPECT_EQ(in.gyro[0], 0.1);
  EXPECT_EQ(in.gyro[1], -0.2);
  EXPECT_EQ(in.gyro[2], -0.3);
  EXPECT_EQ(in.force[2], -9.81);
  EXPECT_EQ(in.clipped, 0);
  m.sec = -5;
  to_imu(m, in);
  EXPECT_EQ(in.stamp_ns, 0u);
}

TEST(Foreign, Px4SamplesKeepPx4sClockInNanosecondsAndTheirClippingFlags) {
  Px4SensorCombined c;
  c.timestamp_us = 987'654'321;  // 16 min since boot
  c.gyro_rad[2] = 34.906586f;    // 2000 deg/s: at the range
  c.accelerometer_m_s2[2] = -9.8f;
  c.gyro_clipping = 4;           // CLIPPING_Z
  c.accelerometer_clipping = 1;  // CLIPPING_X
  ImuIn in;
  to_imu(c, in);
  EXPECT_EQ(in.stamp_ns, 987'654'321'000ull);
  EXPECT_FLOAT_EQ(float(in.gyro[2]), 34.906586f);
  EXPECT_EQ(in.clipped, (4 << kGyroClippedShift) | (1 << kAccelClippedShift));

  Px4VehicleImu v;
  v.timestamp_sample_us = 5'000'000;
  v.delta_angle[0] = 0.004f;  // rad over 4 ms: 1 rad/s
  v.delta_velocity[2] = -0.0392f;
  v.delta_angle_dt_us = v.delta_velocity_dt_us = 4000;
  v.delta_angle_clipping = 2;
  to_imu(v, in);
  EXPECT_EQ(in.stamp_ns, 5'000'000'000ull);
  EXPECT_NEAR(in.gyro[0], 1.0, 1e-6);
  EXPECT_NEAR(in.force[2], -9.8, 1e-5);
  EXPECT_EQ(in.clipped, 2 << kGyroClippedShift);
  v.delta_angle_dt_us = 0;  // no period: not a rate (the engine drops it as non-finite)
  to_imu(v, in);
  EXPECT_FALSE(std::isfinite(in.gyro[0]));
}

TEST(Foreign, TopicsAndNamespaces) {
  const std::string sc = "fmu/out/sensor_combined";
  EXPECT_EQ(foreign_topic("", sc), "rt/fmu/out/sensor_combined");
  EXPECT_EQ(foreign_topic("uav_1", sc), "rt/uav_1/fmu/out/sensor_combined");
  EXPECT_EQ(topic_namespace("rt/fmu/out/sensor_combined", sc), std::string());
  EXPECT_EQ(topic_namespace("rt/px4_2/fmu/out/sensor_combined", sc), std::string("px4_2"));
  EXPECT_EQ(topic_namespace("rt/fleet/uav_3/fmu/out/sensor_combined", sc), std::string("fleet/uav_3"));
  EXPECT_FALSE(topic_namespace("rt/fmu/out/vehicle_imu", sc));
  EXPECT_FALSE(topic_namespace("rt/uav_1fmu/out/sensor_combined", sc));
  EXPECT_FALSE(topic_namespace("rt//fmu/out/sensor_combined", sc));
  EXPECT_FALSE(topic_namespace("rotorguard/imu", sc));
  EXPECT_FALSE(topic_namespace("fmu/out/sensor_combined", sc));
}

TEST(Foreign, DiscoveredNamespacesGetTheirTrailingIntegerOrTheNextFreeId) {
  VehicleNamespaces v(1);
  const auto a = v.assign("uav_2");
  ASSERT_TRUE(a);
  EXPECT_EQ(a->id, 2u);
  EXPECT_TRUE(a->fresh && a->preferred);
  EXPECT_EQ(v.assign("uav_2")->id, 2u);
  EXPECT_FALSE(v.assign("uav_2")->fresh);  // logged once
  EXPECT_EQ(v.assign("")->id, 1u);          // no namespace: --vehicle-id
  const auto clash = v.assign("px4_2");     // 2 is uav_2's
  EXPECT_EQ(clash->id, 3u);
  EXPECT_FALSE(clash->preferred);
  EXPECT_EQ(v.assign("observer")->id, 4u);  // no digits: the next free id
  EXPECT_EQ(v.assign("fleet/uav_12")->id, 12u);
  EXPECT_FALSE(v.listed());
}

TEST(Foreign, ListedNamespacesOnly) {
  VehicleNamespaces v = VehicleNamespaces::parse("uav_1=10,uav_2=20,=7", 1);
  EXPECT_TRUE(v.listed());
  EXPECT_EQ(v.assign("uav_2")->id, 20u);
  EXPECT_EQ(v.assign("")->id, 7u);
  EXPECT_FALSE(v.assign("uav_3"));
  for (const char* bad : {"uav_1", "uav_1=x", "uav_1=1,uav_1=2", "a=1,b=1", "a//b=1", ""}) {
    EXPECT_THROW(VehicleNamespaces::parse(bad, 1), std::invalid_argument) << bad;
  }
}

// The rate of streams as autopilots write them.
TEST(Foreign, TheMeasuredRateOfPx4AndArdupilotTiming) {
  const auto measure = [](const std::vector<std::uint64_t>& steps_us, std::uint64_t start_us) {
    RateEstimator r;
    std::uint64_t t = start_us;
    for (std::size_t i = 0; !r.ready(); ++i) {
      r.add(t * 1000);
      t += steps_us[i % steps_us.size()];
    }
    return r.rate_hz();
  };
  // 250 Hz from 123 s after boot, one sample in ten lost (an 8 ms step).
  EXPECT_NEAR(measure({4000, 4000, 4000, 4000, 8000, 4000, 4000, 4000, 4000, 4000}, 123'000'000), 250.0, 1e-9);
  // PX4 SITL's logged sensor_combined (RflyMAD): 250 Hz with one sample in
  // three lost, and runs of two: the four-step median would say 200 Hz.
  EXPECT_NEAR(measure({4000, 4000, 8000}, 1'188'000), 250.0, 1e-9);
  EXPECT_NEAR(measure({4000, 8000, 4000, 4000, 12000, 8000}, 1'188'000), 250.0, 1e-9);
  // Its first steps as logged (TestCase_1_1000000000.ulg, ms): jitter of a millisecond.
  EXPECT_NEAR(measure({5000, 7000, 4000, 4000, 8000, 4000, 8000, 4000, 4000, 4000, 8000, 8000, 4000, 4000, 8000, 8000,
                       4000, 4000, 4000, 4000, 4000, 8000, 8000, 4000, 4000, 4000, 4000, 4000, 4000, 4000, 4000, 4000,
                       8000, 4000, 4000, 4000, 4000, 9000, 11000, 8000, 8000, 8000, 4000},
                      1'188'000),
              250.0, 2.0);
  // A 4 ms stream whose steps jitter by 0.5 ms and lose samples: 4 ms on the mean.
  EXPECT_NEAR(measure({4000, 4500, 3500, 8000, 4000}, 1'188'000), 250.0, 1e-9);
  // PX4's stock 100 Hz uXRCE-DDS limit on a 250 Hz stream: 8 and 12 ms.
  EXPECT_NEAR(measure({8000, 12000}, 5'000'000), 100.0, 1e-9);
  EXPECT_NEAR(measure({12000, 8000, 12000, 8000, 8000, 12000}, 5'000'000), 100.0, 1.0);
  // AP_DDS: 6 ms, sometimes 7 (its 5 ms gate on a 1 ms loop), on UTC: one
  // 7 ms step in six makes most four-step spans 25 ms (160 Hz; the mean is
  // 162 Hz), well within the 15% that picks the 166.67 Hz model.
  const double ap = measure({6000, 6000, 7000, 6000, 6000, 6000}, 1'767'225'600'000'000ull);
  EXPECT_NEAR(ap, 160.0, 1e-9);
  EXPECT_TRUE(rates_match(1000.0 / 6.0, ap));
  EXPECT_NEAR(measure({6000}, 1'767'225'600'000'000ull), 1000.0 / 6.0, 1e-9);
  RateEstimator few;
  few.add(1), few.add(2);
  EXPECT_EQ(few.rate_hz(), 0.0);
}

TEST(Foreign, TheShippedModelNearestTheRateWithin15Percent) {
  const std::vector<ModelCandidate> px4 = {{"px4-100.rgm", 100}, {"px4-250.rgm", 250}};
  EXPECT_EQ(choose_model(px4, 247.3), 1);
  EXPECT_EQ(choose_model(px4, 100.0), 0);
  EXPECT_EQ(choose_model(px4, 166.7), -1);
  EXPECT_EQ(choose_model(px4, 500.0), -1);
  EXPECT_NE(model_remedy(Source::kPx4, 247.0, px4).find("--model px4-250.rgm"), std::string::npos);
  const std::string none = model_remedy(Source::kPx4, 500.0, px4);
  EXPECT_NE(none.find("no shipped model is for 500 Hz (px4-100.rgm 100 Hz, px4-250.rgm 250 Hz)"), std::string::npos)
      << none;
  EXPECT_NE(none.find("config/campaigns/px4.yaml with imu_rate: 500"), std::string::npos) << none;
  const std::string px4_250 = model_remedy(Source::kPx4, 250.0, {});
  EXPECT_NE(px4_250.find("rotorguard-campaign --preset px4 --seed 1 --out px4.sqlite, then rotorguard-train "
                         "--data px4.sqlite --preset px4-250 --out px4-250.rgm"),
            std::string::npos)
      << px4_250;
  EXPECT_NE(model_remedy(Source::kPx4, 100.0, {}).find("--preset px4-100"), std::string::npos);
  EXPECT_NE(model_remedy(Source::kArdupilot, 166.0, {}).find("--preset ardupilot"), std::string::npos);
  EXPECT_EQ(parse_source("px4"), Source::kPx4);
  EXPECT_THROW(parse_source("mavros"), std::invalid_argument);
}

}  // namespace
}  // namespace rotorguard::inference
