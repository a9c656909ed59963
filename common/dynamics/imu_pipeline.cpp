#include "dynamics/imu_pipeline.hpp"

#include "config/fields.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rotorguard::dynamics {

using config::Schema;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::uint64_t period_ns(double rate_hz) { return static_cast<std::uint64_t>(std::llround(1e9 / rate_hz)); }

// Clips each axis at +-range; the bits of the clipped axes.
std::uint8_t clip(Eigen::Vector3d& v, double range) noexcept {
  std::uint8_t bits = 0;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(v[i]) > range) {
      v[i] = std::copysign(range, v[i]);
      bits = static_cast<std::uint8_t>(bits | (1u << i));
    }
  }
  return bits;
}

}  // namespace

namespace {

using P = ImuPipelineParams;

// The profile's keys, bound to ImuPipelineParams' fields (their defaults).
const config::Fields<P>& imu_pipeline_fields() {
  static const config::Fields<P> fields = [] {
    config::Fields<P> f("an autopilot's IMU pipeline (dynamics/imu_pipeline.hpp)");
    f.bind_required("name", Schema::String("profile name, recorded with each flight"), &P::name);
    f.bind_required("raw_rate", Schema::Number("Hz", 10, 100000, "sensor output data rate"), &P::raw_rate_hz);
    f.bind("gyro_range", Schema::Number("rad/s", 0.1, 1000, "gyro full scale: each axis clips here"), &P::gyro_range);
    f.bind("accel_range", Schema::Number("m/s^2", 1, 10000, "accelerometer full scale: each axis clips here"),
           &P::accel_range);
    f.bind("gyro_cutoff", Schema::Number("Hz", 0, 50000, "second-order low-pass on the gyro; 0: none"),
           &P::gyro_cutoff_hz);
    f.bind("accel_cutoff", Schema::Number("Hz", 0, 50000, "second-order low-pass on the accelerometer; 0: none"),
           &P::accel_cutoff_hz);
    f.choice<P::Integration>("integration", {{"average", P::Integration::kAverage}, {"latest", P::Integration::kLatest}},
                             "average: mean of the raw samples since the last tick (PX4); latest: the newest "
                             "filtered raw sample (ArduPilot)",
                             &P::integration);
    f.bind_required("integration_rate", Schema::Number("Hz", 1, 100000, "PX4 IMU_INTEG_RATE, ArduPilot's loop rate"),
                    &P::integration_rate_hz);
    f.bind_required("output_rate",
                    Schema::Number("Hz", 1, 100000, "the stream's rate: uXRCE-DDS rate limit, AP_DDS gate"),
                    &P::output_rate_hz);
    f.choice<P::Stamp>("stamp", {{"sample", P::Stamp::kSample}, {"publish", P::Stamp::kPublish}},
                       "sample: the integrated sample's own time (PX4); publish: when forwarded (AP_DDS)", &P::stamp);
    f.bind("jitter", Schema::Number("s", 0, 0.01, "each stamp up to this much early, uniform"), &P::jitter_s);
    return f;
  }();
  return fields;
}

}  // namespace

Schema imu_pipeline_schema() { return imu_pipeline_fields().schema(); }

ImuPipelineParams load_imu_pipeline(const std::string& path) {
  const config::Document doc = config::load(path, imu_pipeline_schema());
  const YAML::Node& r = doc.root;
  const ImuPipelineParams p = imu_pipeline_fields().load(r);
  for (const char* key : {"gyro_cutoff", "accel_cutoff"}) {
    if (r[key].as<double>() >= 0.5 * p.raw_rate_hz) {
      throw doc.error_at(r[key], key, "at or above the raw rate's Nyquist frequency (" +
                                          std::to_string(0.5 * p.raw_rate_hz) + " Hz)");
    }
  }
  if (p.integration_rate_hz > p.raw_rate_hz) {
    throw doc.error_at(r["integration_rate"], "integration_rate", "above raw_rate: nothing to integrate");
  }
  if (p.output_rate_hz > p.integration_rate_hz) {
    throw doc.error_at(r["output_rate"], "output_rate",
                       "above integration_rate: the stream cannot carry more samples than are made");
  }
  if (p.jitter_s * p.raw_rate_hz >= 0.5) {
    throw doc.error_at(r["jitter"], "jitter", "half a raw sample period or more: stamps could go back in time");
  }
  return p;
}

LowPass3::LowPass3(double cutoff_hz, double sample_rate_hz) {
  if (cutoff_hz <= 0) return;
  on_ = true;
  const double k = std::tan(kPi * cutoff_hz / sample_rate_hz);  // prewarped
  const double norm = 1.0 / (1.0 + std::sqrt(2.0) * k + k * k);
  b0_ = k * k * norm;
  b1_ = 2.0 * b0_;
  b2_ = b0_;
  a1_ = 2.0 * (k * k - 1.0) * norm;
  a2_ = (1.0 - std::sqrt(2.0) * k + k * k) * norm;
}

void LowPass3::reset(const Eigen::Vector3d& x) noexcept { x1_ = x2_ = y1_ = y2_ = x; }

Eigen::Vector3d LowPass3::apply(const Eigen::Vector3d& x) noexcept {
  if (!on_) return x;
  const Eigen::Vector3d y = b0_ * x + b1_ * x1_ + b2_ * x2_ - a1_ * y1_ - a2_ * y2_;
  x2_ = x1_, x1_ = x, y2_ = y1_, y1_ = y;
  return y;
}

namespace {
// The pipeline's own clipping models the part (its range, its flags): the
// raw samples under it do not saturate first.
ImuParams unbounded(ImuParams p) {
  p.gyro_range = p.accel_range = std::numeric_limits<double>::infinity();
  return p;
}
}  // namespace

ImuPipeline::ImuPipeline(const ImuPipelineParams& params, const ImuParams& noise, std::uint64_t seed)
    : p_(params),
      sensor_(unbounded(noise), params.raw_rate_hz, seed),
      gyro_lp_(params.gyro_cutoff_hz, params.raw_rate_hz),
      accel_lp_(params.accel_cutoff_hz, params.raw_rate_hz),
      raw_period_ns_(period_ns(params.raw_rate_hz)),
      integration_period_ns_(period_ns(params.integration_rate_hz)),
      output_period_ns_(period_ns(params.output_rate_hz)),
      next_raw_ns_(raw_period_ns_),
      next_integration_ns_(integration_period_ns_),
      next_output_ns_(output_period_ns_),
      jitter_rng_(seed ^ 0x4A49545445520000ull) {}

bool ImuPipeline::push(const Eigen::Vector3d& true_gyro, const Eigen::Vector3d& true_specific_force,
                       PipelineSample& out) noexcept {
  const std::uint64_t t = next_raw_ns_;
  next_raw_ns_ = ++raw_index_ * raw_period_ns_;  // no drift from summing a rounded period
  ImuReading raw = sensor_.sample(true_gyro, true_specific_force);
  gyro_clip_ = static_cast<std::uint8_t>(gyro_clip_ | clip(raw.gyro, p_.gyro_range));
  accel_clip_ = static_cast<std::uint8_t>(accel_clip_ | clip(raw.specific_force, p_.accel_range));
  if (!started_) {
    gyro_lp_.reset(raw.gyro);
    accel_lp_.reset(raw.specific_force);
    started_ = true;
  }
  const Eigen::Vector3d gyro = gyro_lp_.apply(raw.gyro);
  const Eigen::Vector3d accel = accel_lp_.apply(raw.specific_force);
  gyro_sum_ += gyro;
  accel_sum_ += accel;
  ++summed_;

  if (t >= next_integration_ns_) {
    while (next_integration_ns_ <= t) next_integration_ns_ += integration_period_ns_;
    const bool average = p_.integration == ImuPipelineParams::Integration::kAverage;
    integrated_.reading.gyro = average ? Eigen::Vector3d(gyro_sum_ / summed_) : gyro;
    integrated_.reading.specific_force = average ? Eigen::Vector3d(accel_sum_ / summed_) : accel;
    integrated_.stamp_ns = t;
    integrated_.gyro_clipped = gyro_clip_;
    integrated_.accel_clipped = accel_clip_;
    gyro_sum_.setZero(), accel_sum_.setZero(), summed_ = 0, gyro_clip_ = accel_clip_ = 0;
    pending_ = true;
  }
  if (t < next_output_ns_) return false;
  while (next_output_ns_ <= t) next_output_ns_ += output_period_ns_;
  if (!pending_) return false;
  pending_ = false;
  out = integrated_;
  if (p_.stamp == ImuPipelineParams::Stamp::kPublish) out.stamp_ns = t;
  if (p_.jitter_s > 0) {
    const double early = p_.jitter_s * 1e9 * static_cast<double>(jitter_rng_() >> 11) * 0x1.0p-53;
    out.stamp_ns -= std::min<std::uint64_t>(out.stamp_ns, static_cast<std::uint64_t>(early));
  }
  out.stamp_ns = std::max(out.stamp_ns, last_stamp_ns_ + 1);
  last_stamp_ns_ = out.stamp_ns;
  return true;
}

config::FileSchema imu_pipeline_file_schema() { return {"IMU pipeline", "config/imu/*.yaml", imu_pipeline_schema}; }

}  // namespace rotorguard::dynamics
