// The compact encoding of a recording's streams: one chunk holds a run of one
// flight's samples of one stream, column by column, as the BLOB of a `chunks`
// row. Integer columns (seq, stamps) are exact. Real columns are fixed point
// at a resolution the stream declares per column, a power of two (2^-17 rad/s
// for a gyro, 2^-14 m/s^2 for an accelerometer: 140 and 78 times finer than
// the least significant bit of a 16-bit IMU at 2000 deg/s and 16 g, and far
// below any IMU's noise),
// the rounding HDF5's scale-offset filter and netCDF's quantization make; a
// column with a value that does not fit (not finite, or beyond 2^52 steps)
// is kept as exact float64 bits instead. Each numeric column is stored as
// is, as deltas or as second differences, whichever needs the fewest bytes
// (a slow signal becomes small integers), zigzag-coded; every column is split
// into byte planes (the k-th byte of every value together) and the whole is
// one zstd frame.
//
// Why by hand: zstd does the compressing; the fixed-point, delta and
// byte-plane transforms around it are a few lines each, and a dependency
// (Blosc) for the shuffle alone would not pay for itself.
//
// Chunk layout (little-endian):
//   "RGC1"  magic
//   u32     samples
//   u8 x3   integer, real and code columns
//   per integer column: u8 transform (0 values, 1 deltas, 2 second differences)
//   per real column:    u8 transform (as above, or 3: float64 bits), i8 resolution exponent e (2^e)
//   u32     payload bytes before compression
//   ...     zstd frame of the payload: each integer and real column as 8 byte
//           planes of `samples` bytes, then each code column's bytes
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace rotorguard::recording::chunk {

struct Columns {
  std::size_t samples = 0;
  std::vector<std::vector<std::int64_t>> ints;  // each `samples` long
  std::vector<std::vector<double>> reals;
  std::vector<std::vector<std::uint8_t>> codes;

  Columns() = default;
  Columns(int n_ints, int n_reals, int n_codes)
      : ints(std::size_t(n_ints)), reals(std::size_t(n_reals)), codes(std::size_t(n_codes)) {}
  void clear() noexcept;
};

// A chunk that is not one, or not of the expected shape: `offset` is the
// byte of the blob where decoding stopped.
class Error : public std::runtime_error {
 public:
  Error(std::size_t offset, const std::string& what)
      : std::runtime_error("byte " + std::to_string(offset) + ": " + what), offset_(offset) {}
  std::size_t offset() const noexcept { return offset_; }

 private:
  std::size_t offset_;
};

// At most this many samples in a chunk (a writer's are far smaller): a
// decoder never allocates more than that on a blob's word.
inline constexpr std::size_t kMaxSamples = std::size_t{1} << 20;

// `exponents`: each real column's resolution, 2^e (one per real column).
std::string encode(const Columns& c, const std::vector<int>& exponents, int level = 3);

// Decodes into `out` (its vectors reused); throws Error when the blob is not
// a chunk with exactly these column counts.
void decode(const void* data, std::size_t size, int n_ints, int n_reals, int n_codes, Columns& out);

}  // namespace rotorguard::recording::chunk
