// Draws for weight initialisation and shuffling that are the same with every
// standard library: std::mt19937_64's output sequence is fixed by the standard,
// its distributions are not, so the CNN uses only the raw 64-bit words.
#pragma once

#include <cstdint>
#include <random>
#include <utility>
#include <vector>

namespace rotorguard::cnn {

// Uniform in [0, 1) on a grid of 2^-24: the top 24 bits, exact in float and double.
inline double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 40) * (1.0 / 16777216.0);
}

// Uniform integer in [0, n), n > 0, without modulo bias (rejects the top partial range).
inline std::uint64_t uniform_index(std::mt19937_64& rng, std::uint64_t n) {
  const std::uint64_t limit = std::mt19937_64::max() - std::mt19937_64::max() % n;
  std::uint64_t draw = rng();
  while (draw >= limit) draw = rng();
  return draw % n;
}

// Fisher-Yates.
template <typename T>
void shuffle(std::vector<T>& values, std::mt19937_64& rng) {
  for (std::size_t i = values.size(); i > 1; --i) std::swap(values[i - 1], values[uniform_index(rng, i)]);
}

}  // namespace rotorguard::cnn
