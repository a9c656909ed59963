#include "recording/chunk.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

namespace chunk = rotorguard::recording::chunk;

namespace {

chunk::Columns sample(std::size_t n, std::uint64_t seed) {
  chunk::Columns c(2, 3, 1);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.01);
  for (std::size_t i = 0; i < n; ++i) {
    c.ints[0].push_back(static_cast<std::int64_t>(i));                  // seq: deltas of 1
    c.ints[1].push_back(static_cast<std::int64_t>(1'000'000'000 + 2'000'000 * i));  // stamps
    c.reals[0].push_back(0.05 * std::sin(0.01 * double(i)) + noise(rng));  // a gyro
    c.reals[1].push_back(-9.81 + noise(rng));                            // an accelerometer
    c.reals[2].push_back(100.0 + 0.001 * double(i) * double(i));         // a smooth position
    c.codes[0].push_back(static_cast<std::uint8_t>(i / 100 % 6));
  }
  c.samples = n;
  return c;
}

const std::vector<int> kExponents = {-17, -14, -16};

}  // namespace

TEST(Chunk, RoundTripIsExactForIntegersAndCodesAndWithinHalfAStepForReals) {
  const chunk::Columns c = sample(3000, 1);
  const std::string blob = chunk::encode(c, kExponents);
  chunk::Columns d;
  chunk::decode(blob.data(), blob.size(), 2, 3, 1, d);
  ASSERT_EQ(d.samples, c.samples);
  EXPECT_EQ(d.ints, c.ints);
  EXPECT_EQ(d.codes, c.codes);
  for (std::size_t k = 0; k < 3; ++k) {
    const double step = std::ldexp(1.0, kExponents[k]);
    double worst = 0;
    for (std::size_t i = 0; i < c.samples; ++i) worst = std::max(worst, std::fabs(d.reals[k][i] - c.reals[k][i]));
    EXPECT_LE(worst, step / 2) << "column " << k;
    EXPECT_GT(worst, 0.0) << "column " << k << ": noise at float64 is not on the grid";
  }
  // Noise costs bytes, the rest nearly nothing: 3000 samples of 2 ints, 3
  // reals and a code in far less than their 8 bytes each.
  EXPECT_LT(blob.size(), 3000u * 6u) << blob.size();
}

TEST(Chunk, ValuesOffTheGridAreKeptExactly) {
  chunk::Columns c(0, 2, 0);
  c.reals[0] = {1.0, std::numeric_limits<double>::quiet_NaN(), -std::numeric_limits<double>::infinity(), 1e300};
  c.reals[1] = {0.25, -0.5, 0.75, 1.0};  // on the grid: exact anyway
  c.samples = 4;
  const std::string blob = chunk::encode(c, {-10, -2});
  chunk::Columns d;
  chunk::decode(blob.data(), blob.size(), 0, 2, 0, d);
  EXPECT_EQ(d.reals[0][0], 1.0);
  EXPECT_TRUE(std::isnan(d.reals[0][1]));
  EXPECT_EQ(d.reals[0][2], -std::numeric_limits<double>::infinity());
  EXPECT_EQ(d.reals[0][3], 1e300);
  EXPECT_EQ(d.reals[1], c.reals[1]);
}

TEST(Chunk, ExtremeIntegersAndAnEmptyChunkRoundTrip) {
  chunk::Columns c(1, 0, 0);
  c.ints[0] = {std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max(), 0, -1,
               std::numeric_limits<std::int64_t>::max()};
  c.samples = 5;
  chunk::Columns d;
  const std::string blob = chunk::encode(c, {});
  chunk::decode(blob.data(), blob.size(), 1, 0, 0, d);
  EXPECT_EQ(d.ints, c.ints);
  chunk::Columns empty(1, 1, 1);
  const std::string e = chunk::encode(empty, {-3});
  chunk::decode(e.data(), e.size(), 1, 1, 1, d);
  EXPECT_EQ(d.samples, 0u);
}

TEST(Chunk, BadBlobsAreRefusedNamingTheByte) {
  const chunk::Columns c = sample(500, 2);
  const std::string blob = chunk::encode(c, kExponents);
  chunk::Columns d;
  const auto refuse = [&](const std::string& b, int ints, int reals, int codes, std::size_t byte, const char* what) {
    try {
      chunk::decode(b.data(), b.size(), ints, reals, codes, d);
      ADD_FAILURE() << "decoded: " << what;
    } catch (const chunk::Error& e) {
      EXPECT_EQ(e.offset(), byte) << what << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find("byte " + std::to_string(byte)), std::string::npos) << e.what();
    }
  };
  refuse(blob.substr(0, 5), 2, 3, 1, 5, "cut in the header");
  std::string magic = blob;
  magic[0] = 'X';
  refuse(magic, 2, 3, 1, 0, "magic");
  refuse(blob, 2, 2, 1, 8, "another stream's shape");
  std::string transform = blob;
  transform[11] = 9;
  refuse(transform, 2, 3, 1, 11, "unknown transform");
  refuse(blob.substr(0, blob.size() - 10), 2, 3, 1, 11 + 2 + 6 + 4, "cut in the zstd frame");
  std::string size = blob;
  size[11 + 2 + 6] ^= 1;
  refuse(size, 2, 3, 1, 11 + 2 + 6, "payload size");
}
