// An autopilot's IMU pipeline between the sensor and the stream a detector
// reads: what PX4's sensor_combined and ArduPilot's AP_DDS IMU topic are made
// of, instead of the truth point-sampled at the stream's rate.
//
//   raw sampling    the sensor's output data rate (raw_rate, 1-8 kHz on a
//                   flight controller), white noise and bias random walk
//                   discretised at that rate (ImuModel);
//   clipping        each axis saturates at the sensor's range (gyro_range,
//                   accel_range), the way a MEMS part clips under vibration;
//   low-pass        an optional second-order Butterworth per axis at the raw
//                   rate (gyro_cutoff, accel_cutoff; 0: none): ArduPilot's
//                   INS_GYRO_FILTER / INS_ACCEL_FILTER (20 Hz by default),
//                   which its published IMU carries. PX4's sensor_combined does
//                   not: IMU_GYRO_CUTOFF filters only the rate controller's
//                   input (vehicle_angular_velocity), sensor_combined is the
//                   raw samples integrated;
//   integration     at integration_rate: `average`, the mean of the raw
//                   samples since the last tick (PX4's delta angle / dt at
//                   IMU_INTEG_RATE: a boxcar, itself a low-pass), or `latest`,
//                   the newest filtered raw sample (ArduPilot's loop reading
//                   the filtered gyro at SCHED_LOOP_RATE);
//   forwarding      at output_rate, the newest integrated sample not sent yet
//                   (uXRCE-DDS's per-topic rate limit, AP_DDS's 6 ms gate);
//                   PX4 keeps the sample's own stamp (`stamp: sample`: a 250 Hz
//                   stream forwarded at 100 Hz steps 8 and 12 ms), AP_DDS
//                   stamps it when it publishes (`stamp: publish`);
//   jitter          each stamp up to `jitter` earlier than the raw sample that
//                   closed it (a driver's timestamp of a FIFO read), seeded.
//
// Ticks fall on the first raw sample at or after their time, so rates need
// not divide each other (ArduPilot's 400 Hz loop on a 1 kHz sensor). The
// `ideal` profile (no pipeline) is the plant's point sampling at imu_rate.
// Deterministic for a seed; push() allocates nothing.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <random>

#include "dynamics/imu.hpp"
#include "dynamics/imu_pipeline_params.hpp"

namespace rotorguard::dynamics {

// Second-order Butterworth low-pass (bilinear transform, prewarped), one axis
// triple; a cutoff of 0 passes the signal through.
class LowPass3 {
 public:
  LowPass3() = default;
  LowPass3(double cutoff_hz, double sample_rate_hz);
  Eigen::Vector3d apply(const Eigen::Vector3d& x) noexcept;
  // Starts at steady state on x (no start-up transient from zero).
  void reset(const Eigen::Vector3d& x) noexcept;

 private:
  bool on_ = false;
  double b0_ = 1, b1_ = 0, b2_ = 0, a1_ = 0, a2_ = 0;
  Eigen::Vector3d x1_{0, 0, 0}, x2_{0, 0, 0}, y1_{0, 0, 0}, y2_{0, 0, 0};
};

struct PipelineSample {
  std::uint64_t stamp_ns = 0;
  ImuReading reading;
  std::uint8_t gyro_clipped = 0, accel_clipped = 0;  // per axis bits (1 x, 2 y, 4 z) over the sample's raw samples
};

class ImuPipeline {
 public:
  ImuPipeline(const ImuPipelineParams& params, const ImuParams& noise, std::uint64_t seed);

  // The time of the next raw sample [ns]: sample the truth there and push it.
  std::uint64_t next_raw_ns() const noexcept { return next_raw_ns_; }
  // One raw sample of the truth at next_raw_ns(); true when `out` holds a
  // sample for the stream.
  bool push(const Eigen::Vector3d& true_gyro, const Eigen::Vector3d& true_specific_force,
            PipelineSample& out) noexcept;

  const ImuPipelineParams& params() const noexcept { return p_; }

 private:
  ImuPipelineParams p_;
  ImuModel sensor_;
  LowPass3 gyro_lp_, accel_lp_;
  bool started_ = false;
  std::uint64_t raw_period_ns_, integration_period_ns_, output_period_ns_;
  std::uint64_t raw_index_ = 1, next_raw_ns_;
  std::uint64_t next_integration_ns_, next_output_ns_;
  // Integration since the last tick.
  Eigen::Vector3d gyro_sum_{0, 0, 0}, accel_sum_{0, 0, 0};
  int summed_ = 0;
  std::uint8_t gyro_clip_ = 0, accel_clip_ = 0;
  // The newest integrated sample, and whether it was forwarded.
  PipelineSample integrated_;
  bool pending_ = false;
  std::uint64_t last_stamp_ns_ = 0;
  std::mt19937_64 jitter_rng_;
};

}  // namespace rotorguard::dynamics
