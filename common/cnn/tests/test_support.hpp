// Inputs for the cnn tests: seeded random values and data sets, and the network
// the brief measures (6 x 128 window, 21 classes).
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "cnn/layer_spec.hpp"
#include "cnn/random.hpp"
#include "cnn/trainer.hpp"

namespace rotorguard::cnn::test {

// Uniform in [-scale, scale).
template <typename Scalar>
std::vector<Scalar> random_values(std::size_t n, std::uint64_t seed, double scale = 1.0) {
  std::mt19937_64 rng(seed);
  std::vector<Scalar> v(n);
  for (auto& x : v) x = static_cast<Scalar>((2.0 * uniform01(rng) - 1.0) * scale);
  return v;
}

inline std::vector<int> random_labels(std::size_t n, int classes, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<int> y(n);
  for (auto& label : y) label = static_cast<int>(uniform_index(rng, std::uint64_t(classes)));
  return y;
}

// Conv(16,k5,d1)-ReLU-Conv(32,k5,d2)-ReLU-Conv(32,k5,d4)-ReLU-GlobalAvgPool-Dense(classes).
inline NetworkSpec representative_spec() {
  return {LayerSpec::conv1d(16, 5, 1), LayerSpec::relu(), LayerSpec::conv1d(32, 5, 2), LayerSpec::relu(),
          LayerSpec::conv1d(32, 5, 4), LayerSpec::relu(), LayerSpec::global_avg_pool(), LayerSpec::dense()};
}

// Noise windows with random labels: for speed and determinism checks, not for learning.
inline Dataset random_dataset(std::size_t n, int channels, int window, int classes, std::uint64_t seed) {
  Dataset d;
  d.channels = channels;
  d.window = window;
  d.classes = classes;
  d.x = random_values<float>(n * std::size_t(channels) * window, seed);
  d.y = random_labels(n, classes, seed + 1);
  return d;
}

}  // namespace rotorguard::cnn::test
