// The parameters of an autopilot's IMU pipeline (dynamics/imu_pipeline.hpp
// says what each stage does), as a profile file in config/imu/ gives them.
#pragma once

#include <string>

#include "config/schema.hpp"
#include "config/print_schema.hpp"

namespace rotorguard::dynamics {

struct ImuPipelineParams {
  std::string name = "ideal";        // profile name, recorded with each flight
  double raw_rate_hz = 1000;         // sensor output data rate [Hz]
  double gyro_range = 34.9066;       // [rad/s] (2000 deg/s)
  double accel_range = 156.9064;     // [m/s^2] (16 g)
  double gyro_cutoff_hz = 0;         // second-order low-pass at raw rate [Hz]; 0: none
  double accel_cutoff_hz = 0;
  enum class Integration { kAverage, kLatest } integration = Integration::kAverage;
  double integration_rate_hz = 250;  // [Hz]
  double output_rate_hz = 250;       // what reaches the reader [Hz] (at most integration_rate)
  enum class Stamp { kSample, kPublish } stamp = Stamp::kSample;
  double jitter_s = 0;               // stamps up to this much early [s], uniform
};

config::Schema imu_pipeline_schema();
config::FileSchema imu_pipeline_file_schema();
// Loads and validates an IMU pipeline profile (config/imu/*.yaml); throws config::ConfigError.
ImuPipelineParams load_imu_pipeline(const std::string& path);

}  // namespace rotorguard::dynamics
