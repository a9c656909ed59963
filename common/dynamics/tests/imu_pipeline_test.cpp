// The autopilot IMU pipeline (dynamics/imu_pipeline.hpp) against what its
// stages must do: the stream's stamps and rate, averaging, clipping, the
// low-pass's gain, the noise left after integration, and the shipped profiles.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

#include "config/schema.hpp"
#include "dynamics/imu_pipeline.hpp"

namespace rotorguard::dynamics {
namespace {

constexpr double kPi = 3.14159265358979323846;

ImuParams silent() { return ImuParams{0, 0, 0, 0}; }

ImuPipelineParams px4_like() {
  ImuPipelineParams p;
  p.name = "test";
  p.raw_rate_hz = 1000;
  p.integration_rate_hz = 250;
  p.output_rate_hz = 250;
  return p;
}

// Runs `seconds` of raw samples of truth(t) through the pipeline; the stream it makes.
template <class Truth>
std::vector<PipelineSample> run(ImuPipeline& pipe, std::uint64_t ms, Truth truth) {
  std::vector<PipelineSample> out;
  PipelineSample s;
  while (pipe.next_raw_ns() <= ms * 1'000'000u) {
    const double t = static_cast<double>(pipe.next_raw_ns()) * 1e-9;
    Eigen::Vector3d gyro, force;
    truth(t, gyro, force);
    if (pipe.push(gyro, force, s)) out.push_back(s);
  }
  return out;
}

void still(double, Eigen::Vector3d& gyro, Eigen::Vector3d& force) {
  gyro = {0.1, -0.2, 0.3};
  force = {0, 0, -9.80665};
}

// Tests run in the source tree (rotorguard_gtest).
std::string shipped(const char* name) { return std::string("config/imu/") + name; }

TEST(ImuPipeline, Px4At250HzStampsEveryIntegrationEndAndAveragesItsRawSamples) {
  ImuPipeline pipe(px4_like(), silent(), 1);
  // A rate ramp: the mean over the 4 raw samples ending at t is the ramp at t - 1.5 ms.
  const auto out = run(pipe, 2000, [](double t, Eigen::Vector3d& g, Eigen::Vector3d& f) {
    g = {t, 0, 0};
    f = {0, 0, -9.80665};
  });
  ASSERT_EQ(out.size(), 500u);  // 2 s at 250 Hz
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].stamp_ns, (i + 1) * 4'000'000u);
    EXPECT_NEAR(out[i].reading.gyro.x(), static_cast<double>(i + 1) * 0.004 - 0.0015, 1e-12);
    EXPECT_NEAR(out[i].reading.specific_force.z(), -9.80665, 1e-12);
  }
}

TEST(ImuPipeline, ForwardingAt100HzOfA250HzStreamSteps8And12Ms) {
  ImuPipelineParams p = px4_like();
  p.output_rate_hz = 100;
  ImuPipeline pipe(p, silent(), 1);
  const auto out = run(pipe, 1000, still);
  ASSERT_EQ(out.size(), 100u);
  int eights = 0, twelves = 0;
  for (std::size_t i = 1; i < out.size(); ++i) {
    const std::uint64_t step = out[i].stamp_ns - out[i - 1].stamp_ns;
    eights += step == 8'000'000u;
    twelves += step == 12'000'000u;
  }
  EXPECT_EQ(eights + twelves, 99);  // nothing else
  EXPECT_GE(eights, 49);
  EXPECT_GE(twelves, 49);
  EXPECT_EQ(out[0].stamp_ns, 8'000'000u);  // the newest 250 Hz sample at 10 ms is the one of 8 ms
}

TEST(ImuPipeline, PublishStampsAreTheForwardingTicks) {
  ImuPipeline pipe(load_imu_pipeline(shipped("ardupilot.yaml")), silent(), 1);
  const auto out = run(pipe, 1200, still);
  ASSERT_EQ(out.size(), 200u);  // 166.7 Hz
  for (std::size_t i = 0; i < out.size(); ++i) EXPECT_EQ(out[i].stamp_ns, (i + 1) * 6'000'000u);
}

TEST(ImuPipeline, EachAxisClipsAtTheRangeAndSaysSo) {
  ImuPipeline pipe(px4_like(), silent(), 1);
  // 60 rad/s about x for 10 ms from 0.1 s: beyond 2000 deg/s.
  const auto out = run(pipe, 200, [](double t, Eigen::Vector3d& g, Eigen::Vector3d& f) {
    g = {t > 0.1005 && t <= 0.1105 ? 60.0 : 0.0, -1.0, 0.0};
    f = {0, 0, t > 0.1005 && t <= 0.1105 ? -200.0 : -9.8};
  });
  int clipped = 0;
  for (const PipelineSample& s : out) {
    EXPECT_LE(std::abs(s.reading.gyro.x()), 34.9066 + 1e-9);
    EXPECT_GE(s.reading.specific_force.z(), -156.9064 - 1e-9);
    if (s.gyro_clipped) {
      ++clipped;
      EXPECT_EQ(s.gyro_clipped, 1);    // x only
      EXPECT_EQ(s.accel_clipped, 4);   // z only
    }
  }
  EXPECT_EQ(clipped, 3);  // the 4 ms samples that hold any of the 10 clipped raw samples: 104, 108, 112 ms
}

// Amplitude of the x gyro of a stream after its start-up.
double amplitude(const std::vector<PipelineSample>& out) {
  double hi = 0;
  for (std::size_t i = out.size() / 2; i < out.size(); ++i) hi = std::max(hi, std::abs(out[i].reading.gyro.x()));
  return hi;
}

TEST(ImuPipeline, TheLowPassPassesSlowMotionAndStopsMotorVibration) {
  ImuPipelineParams p = px4_like();
  p.gyro_cutoff_hz = 20;
  p.integration = ImuPipelineParams::Integration::kLatest;
  p.integration_rate_hz = p.output_rate_hz = 1000;  // every filtered raw sample
  auto sine = [](double f_hz) {
    return [f_hz](double t, Eigen::Vector3d& g, Eigen::Vector3d& f) {
      g = {std::sin(2 * kPi * f_hz * t), 0, 0};
      f = {0, 0, -9.8};
    };
  };
  ImuPipeline slow(p, silent(), 1), fast(p, silent(), 1);
  // Second-order Butterworth through the bilinear transform: |H(f)| = 1 /
  // sqrt(1 + (tan(pi f / fs) / tan(pi fc / fs))^4); the peak of 10 samples a
  // cycle at 100 Hz is within cos(pi / 10) of the amplitude.
  const auto gain = [](double f) {
    return 1.0 / std::sqrt(1 + std::pow(std::tan(kPi * f / 1000) / std::tan(kPi * 20 / 1000), 4));
  };
  EXPECT_NEAR(amplitude(run(slow, 4000, sine(2.0))), gain(2.0), 0.01);
  const double a100 = amplitude(run(fast, 4000, sine(100.0)));
  EXPECT_LE(a100, gain(100.0) * 1.001);
  EXPECT_GE(a100, gain(100.0) * std::cos(kPi / 10));
  EXPECT_LT(a100, 0.04);  // 100 Hz motor vibration: 4% left
}

TEST(ImuPipeline, AveragingFourRawSamplesHalvesTheWhiteNoise) {
  ImuParams noise = silent();
  noise.gyro_noise_density = 1e-3;  // [rad/s/sqrt(Hz)]: sigma 0.0316 rad/s per raw sample at 1 kHz
  ImuPipeline pipe(px4_like(), noise, 7);
  const auto out = run(pipe, 40000, still);
  double sum = 0, sq = 0;
  for (const PipelineSample& s : out) sum += s.reading.gyro.y(), sq += s.reading.gyro.y() * s.reading.gyro.y();
  const double n = static_cast<double>(out.size());
  const double sigma = std::sqrt(sq / n - (sum / n) * (sum / n));
  EXPECT_NEAR(sigma, 1e-3 * std::sqrt(1000.0) / 2.0, 0.03 * 1e-3 * std::sqrt(1000.0) / 2.0);
}

TEST(ImuPipeline, JitterMovesStampsEarlierButNeverBackwards) {
  ImuPipelineParams p = px4_like();
  p.jitter_s = 50e-6;
  ImuPipeline a(p, silent(), 3), b(p, silent(), 3);
  const auto out = run(a, 1000, still), again = run(b, 1000, still);
  ASSERT_EQ(out.size(), 250u);
  bool moved = false;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const std::uint64_t nominal = (i + 1) * 4'000'000u;
    EXPECT_LE(out[i].stamp_ns, nominal);
    EXPECT_GE(out[i].stamp_ns, nominal - 50'000u);
    EXPECT_EQ(out[i].stamp_ns, again[i].stamp_ns);  // seeded
    if (i > 0) EXPECT_GT(out[i].stamp_ns, out[i - 1].stamp_ns);
    moved = moved || out[i].stamp_ns != nominal;
  }
  EXPECT_TRUE(moved);
}

TEST(ImuPipeline, TheShippedProfilesLoad) {
  EXPECT_EQ(load_imu_pipeline(shipped("px4.yaml")).output_rate_hz, 250.0);
  EXPECT_EQ(load_imu_pipeline(shipped("px4-100.yaml")).output_rate_hz, 100.0);
  const ImuPipelineParams ap = load_imu_pipeline(shipped("ardupilot.yaml"));
  EXPECT_NEAR(1e9 / ap.output_rate_hz, 6e6, 1e-3);
  EXPECT_EQ(ap.gyro_cutoff_hz, 20.0);
}

TEST(ImuPipeline, AProfileThatCannotWorkIsRefusedWithItsLineAndKey) {
  const std::string path = ::testing::TempDir() + "/bad_pipeline.yaml";
  std::ofstream(path) << "name: bad\nraw_rate: 1000\nintegration_rate: 250\noutput_rate: 500\n";
  try {
    load_imu_pipeline(path);
    FAIL() << "accepted an output rate above the integration rate";
  } catch (const config::ConfigError& e) {
    EXPECT_EQ(e.line(), 4);
    EXPECT_EQ(e.key(), "output_rate");
  }
  std::ofstream(path) << "name: bad\nraw_rate: 1000\ngyro_cutoff: 600\nintegration_rate: 250\noutput_rate: 250\n";
  try {
    load_imu_pipeline(path);
    FAIL() << "accepted a cutoff above Nyquist";
  } catch (const config::ConfigError& e) {
    EXPECT_EQ(e.key(), "gyro_cutoff");
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace rotorguard::dynamics
