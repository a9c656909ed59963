#include "recording/chunk.hpp"

#include <zstd.h>

#include <cmath>
#include <cstring>

namespace rotorguard::recording::chunk {
namespace {

constexpr char kMagic[4] = {'R', 'G', 'C', '1'};
constexpr std::size_t kHeader = 4 + 4 + 3;
constexpr std::uint8_t kFloat64 = 3;

std::uint64_t zigzag(std::int64_t v) { return (static_cast<std::uint64_t>(v) << 1) ^ static_cast<std::uint64_t>(v >> 63); }
std::int64_t unzigzag(std::uint64_t v) { return static_cast<std::int64_t>(v >> 1) ^ -static_cast<std::int64_t>(v & 1); }

// Wrapping arithmetic on the values' two's complement: exact both ways.
std::uint64_t u(std::int64_t v) { return static_cast<std::uint64_t>(v); }

std::size_t bytes_of(std::uint64_t z) {
  std::size_t b = 0;
  while (z) ++b, z >>= 8;
  return b;
}

// The column as the transform that needs the fewest significant bytes.
std::uint8_t transform(const std::vector<std::int64_t>& v, std::vector<std::uint64_t>& out) {
  const std::size_t n = v.size();
  std::size_t cost[3] = {0, 0, 0};
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t a = i ? u(v[i - 1]) : 0, b = i > 1 ? u(v[i - 2]) : 0;
    cost[0] += bytes_of(zigzag(v[i]));
    cost[1] += bytes_of(zigzag(static_cast<std::int64_t>(u(v[i]) - a)));
    cost[2] += bytes_of(zigzag(static_cast<std::int64_t>(u(v[i]) - 2 * a + b)));
  }
  std::uint8_t t = 0;
  for (std::uint8_t k = 1; k < 3; ++k)
    if (cost[k] < cost[t]) t = k;
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t a = i ? u(v[i - 1]) : 0, b = i > 1 ? u(v[i - 2]) : 0;
    out[i] = zigzag(static_cast<std::int64_t>(t == 0 ? u(v[i]) : t == 1 ? u(v[i]) - a : u(v[i]) - 2 * a + b));
  }
  return t;
}

void untransform(std::uint8_t t, std::vector<std::uint64_t>& z, std::vector<std::int64_t>& out) {
  const std::size_t n = z.size();
  out.resize(n);
  std::uint64_t a = 0, b = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t d = u(unzigzag(z[i]));
    const std::uint64_t v = t == 0 ? d : t == 1 ? a + d : 2 * a - b + d;
    out[i] = static_cast<std::int64_t>(v);
    b = a;
    a = v;
  }
}

void planes(const std::vector<std::uint64_t>& values, std::uint8_t* out) {
  const std::size_t n = values.size();
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t v = values[i];
    for (std::size_t b = 0; b < 8; ++b, v >>= 8) out[b * n + i] = static_cast<std::uint8_t>(v);
  }
}

void unplanes(const std::uint8_t* in, std::size_t n, std::vector<std::uint64_t>& values) {
  values.assign(n, 0);
  for (std::size_t b = 0; b < 8; ++b) {
    const std::uint8_t* p = in + b * n;
    for (std::size_t i = 0; i < n; ++i) values[i] |= static_cast<std::uint64_t>(p[i]) << (8 * b);
  }
}

void put32(std::uint8_t* p, std::uint32_t v) {
  for (int b = 0; b < 4; ++b) p[b] = static_cast<std::uint8_t>(v >> (8 * b));
}

}  // namespace

void Columns::clear() noexcept {
  samples = 0;
  for (auto& c : ints) c.clear();
  for (auto& c : reals) c.clear();
  for (auto& c : codes) c.clear();
}

std::string encode(const Columns& c, const std::vector<int>& exponents, int level) {
  const std::size_t n = c.samples;
  for (const auto& v : c.ints)
    if (v.size() != n) throw std::invalid_argument("chunk: an integer column's length is not the sample count");
  for (const auto& v : c.reals)
    if (v.size() != n) throw std::invalid_argument("chunk: a real column's length is not the sample count");
  for (const auto& v : c.codes)
    if (v.size() != n) throw std::invalid_argument("chunk: a code column's length is not the sample count");
  if (exponents.size() != c.reals.size()) throw std::invalid_argument("chunk: one resolution per real column");
  if (c.ints.size() > 255 || c.reals.size() > 255 || c.codes.size() > 255 || n > kMaxSamples)
    throw std::invalid_argument("chunk: too many columns or samples");

  const std::size_t numeric = c.ints.size() + c.reals.size();
  const std::size_t raw = n * (8 * numeric + c.codes.size());
  std::vector<std::uint8_t> payload(raw), header;
  std::uint8_t* at = payload.data();
  std::vector<std::uint64_t> z;
  for (const auto& col : c.ints) {
    header.push_back(transform(col, z));
    planes(z, at);
    at += 8 * n;
  }
  std::vector<std::int64_t> fixed(n);
  for (std::size_t k = 0; k < c.reals.size(); ++k) {
    const auto& col = c.reals[k];
    const int e = exponents[k];
    if (e < -127 || e > 127) throw std::invalid_argument("chunk: resolution exponent out of range");
    bool fits = true;
    const double inverse = std::ldexp(1.0, -e);  // a power of two: the product is exact
    for (std::size_t i = 0; i < n && fits; ++i) {
      const double q = col[i] * inverse;
      fits = std::isfinite(q) && std::fabs(q) < 0x1p52;
      if (fits) fixed[i] = static_cast<std::int64_t>(std::nearbyint(q));
    }
    if (fits) {
      header.push_back(transform(fixed, z));
    } else {
      header.push_back(kFloat64);
      z.resize(n);
      for (std::size_t i = 0; i < n; ++i) std::memcpy(&z[i], &col[i], 8);
    }
    header.push_back(static_cast<std::uint8_t>(static_cast<std::int8_t>(e)));
    planes(z, at);
    at += 8 * n;
  }
  for (const auto& col : c.codes) {
    if (n) std::memcpy(at, col.data(), n);
    at += n;
  }

  std::string out(kHeader + header.size() + 4 + ZSTD_compressBound(raw), '\0');
  auto* o = reinterpret_cast<std::uint8_t*>(out.data());
  std::memcpy(o, kMagic, 4);
  put32(o + 4, static_cast<std::uint32_t>(n));
  o[8] = static_cast<std::uint8_t>(c.ints.size());
  o[9] = static_cast<std::uint8_t>(c.reals.size());
  o[10] = static_cast<std::uint8_t>(c.codes.size());
  std::size_t pos = kHeader;
  if (!header.empty()) std::memcpy(o + pos, header.data(), header.size());
  pos += header.size();
  put32(o + pos, static_cast<std::uint32_t>(raw));
  pos += 4;
  const std::size_t zn = ZSTD_compress(o + pos, out.size() - pos, payload.data(), raw, level);
  if (ZSTD_isError(zn)) throw std::runtime_error(std::string("chunk: zstd: ") + ZSTD_getErrorName(zn));
  out.resize(pos + zn);
  return out;
}

void decode(const void* data, std::size_t size, int n_ints, int n_reals, int n_codes, Columns& out) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  if (size < kHeader) throw Error(size, "a chunk is at least " + std::to_string(kHeader) + " bytes; this one ends");
  if (std::memcmp(p, kMagic, 4) != 0) throw Error(0, "not a rotorguard chunk (magic)");
  const auto get32 = [&](std::size_t at) {
    return std::uint32_t(p[at]) | std::uint32_t(p[at + 1]) << 8 | std::uint32_t(p[at + 2]) << 16 |
           std::uint32_t(p[at + 3]) << 24;
  };
  const std::size_t n = get32(4);
  if (n > kMaxSamples) {
    throw Error(4, std::to_string(n) + " samples, more than a chunk holds (" + std::to_string(kMaxSamples) + ")");
  }
  if (p[8] != n_ints || p[9] != n_reals || p[10] != n_codes) {
    throw Error(8, "columns " + std::to_string(p[8]) + "/" + std::to_string(p[9]) + "/" + std::to_string(p[10]) +
                       " (integer/real/code), the stream has " + std::to_string(n_ints) + "/" +
                       std::to_string(n_reals) + "/" + std::to_string(n_codes));
  }
  const std::size_t header = std::size_t(n_ints) + 2 * std::size_t(n_reals);
  std::size_t pos = kHeader;
  if (size < pos + header + 4) throw Error(size, "the chunk ends in its header");
  const std::uint8_t* h = p + pos;
  for (int k = 0; k < n_ints; ++k)
    if (h[k] > 2) throw Error(pos + std::size_t(k), "unknown transform " + std::to_string(h[k]));
  for (int k = 0; k < n_reals; ++k)
    if (h[n_ints + 2 * k] > kFloat64)
      throw Error(pos + std::size_t(n_ints + 2 * k), "unknown transform " + std::to_string(h[n_ints + 2 * k]));
  pos += header;
  const std::size_t raw = get32(pos);
  pos += 4;
  const std::size_t expect = n * (8 * std::size_t(n_ints + n_reals) + std::size_t(n_codes));
  if (raw != expect) {
    throw Error(pos - 4, "payload of " + std::to_string(raw) + " bytes, " + std::to_string(n) + " samples need " +
                             std::to_string(expect));
  }
  const unsigned long long frame = ZSTD_getFrameContentSize(p + pos, size - pos);
  if (frame != raw) throw Error(pos, "not a zstd frame of the payload's size");
  std::vector<std::uint8_t> payload(raw);
  const std::size_t got = ZSTD_decompress(payload.data(), raw, p + pos, size - pos);
  if (ZSTD_isError(got) || got != raw) {
    throw Error(pos, std::string("zstd: ") + (ZSTD_isError(got) ? ZSTD_getErrorName(got) : "short payload"));
  }
  out.samples = n;
  out.ints.resize(std::size_t(n_ints));
  out.reals.resize(std::size_t(n_reals));
  out.codes.resize(std::size_t(n_codes));
  const std::uint8_t* at = payload.data();
  std::vector<std::uint64_t> z;
  for (int k = 0; k < n_ints; ++k) {
    unplanes(at, n, z);
    at += 8 * n;
    untransform(h[k], z, out.ints[std::size_t(k)]);
  }
  std::vector<std::int64_t> fixed;
  for (int k = 0; k < n_reals; ++k) {
    const std::uint8_t t = h[n_ints + 2 * k];
    const int e = static_cast<std::int8_t>(h[n_ints + 2 * k + 1]);
    unplanes(at, n, z);
    at += 8 * n;
    auto& col = out.reals[std::size_t(k)];
    col.resize(n);
    if (t == kFloat64) {
      for (std::size_t i = 0; i < n; ++i) std::memcpy(&col[i], &z[i], 8);
    } else {
      untransform(t, z, fixed);
      // A power of two times an integer below 2^53: exact, as ldexp would be.
      const double scale = std::ldexp(1.0, e);
      for (std::size_t i = 0; i < n; ++i) col[i] = static_cast<double>(fixed[i]) * scale;
    }
  }
  for (auto& col : out.codes) {
    col.assign(at, at + n);
    at += n;
  }
}

}  // namespace rotorguard::recording::chunk
