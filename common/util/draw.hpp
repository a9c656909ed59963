// Draws that are the same on every machine and standard library (unlike
// std::uniform_real_distribution): what makes a campaign's seed repeat its
// flights bit for bit.
#pragma once

#include <cstdint>
#include <random>

namespace rotorguard::util {

// Uniform in [0, 1) from the top 53 bits of one draw.
inline double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// Uniform in [lo, hi].
inline double uniform(std::mt19937_64& rng, double lo, double hi) { return lo + (hi - lo) * uniform01(rng); }

}  // namespace rotorguard::util
