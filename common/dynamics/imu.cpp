#include "dynamics/imu.hpp"

#include <cmath>

namespace rotorguard::dynamics {

ImuModel::ImuModel(const ImuParams& params, double rate_hz, std::uint64_t seed)
    : gyro_range_(params.gyro_range), accel_range_(params.accel_range), rng_(seed) {
  const double dt = 1.0 / rate_hz;
  // White noise of density N sampled at dt has sigma N / sqrt(dt); a random walk of
  // density B advances by B sqrt(dt) per sample.
  gyro_sigma_ = params.gyro_noise_density / std::sqrt(dt);
  accel_sigma_ = params.accel_noise_density / std::sqrt(dt);
  gyro_bias_step_ = params.gyro_random_walk * std::sqrt(dt);
  accel_bias_step_ = params.accel_random_walk * std::sqrt(dt);
}

Eigen::Vector3d ImuModel::gaussian3() noexcept {
  const double a = normal_(rng_);
  const double b = normal_(rng_);
  const double c = normal_(rng_);
  return {a, b, c};
}

ImuReading ImuModel::sample(const Eigen::Vector3d& true_gyro,
                            const Eigen::Vector3d& true_specific_force) noexcept {
  gyro_bias_ += gyro_bias_step_ * gaussian3();
  accel_bias_ += accel_bias_step_ * gaussian3();
  ImuReading r;
  r.gyro = true_gyro + gyro_bias_ + gyro_sigma_ * gaussian3();
  r.specific_force = true_specific_force + accel_bias_ + accel_sigma_ * gaussian3();
  r.gyro = r.gyro.cwiseMax(-gyro_range_).cwiseMin(gyro_range_);
  r.specific_force = r.specific_force.cwiseMax(-accel_range_).cwiseMin(accel_range_);
  return r;
}

}  // namespace rotorguard::dynamics
