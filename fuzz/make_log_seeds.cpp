// Writes the seed corpora of fuzz_ulog and fuzz_dataflash into DIR/<target>/:
// small logs built byte by byte as PX4 and ArduPilot write them (the tests'
// builders, common/logs/tests/builders.hpp), so that no flight log is kept in
// the repository; and fuzz_chunk's: a chunk of each stream as a recorder
// encodes it. deploy/fuzz.sh runs it before the fuzzers:
//   build-san/fuzz/make_log_seeds DIR
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "logs/tests/builders.hpp"
#include "recording/chunk.hpp"
#include "recording/streams.hpp"

namespace {

using rotorguard::logs::testing::DfBuilder;
using rotorguard::logs::testing::UlogBuilder;

void write(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!f) throw std::runtime_error(path.string() + ": cannot write");
}

std::vector<std::uint8_t> sensor_combined(std::uint64_t t, float g) {
  std::vector<std::uint8_t> p;
  UlogBuilder::put(p, t);
  for (float v : {g, 0.5f, -0.25f}) UlogBuilder::put(p, v);
  UlogBuilder::put(p, std::uint32_t(4000));
  UlogBuilder::put(p, std::int32_t(0));
  for (float v : {0.1f, -0.2f, -9.81f}) UlogBuilder::put(p, v);
  UlogBuilder::put(p, std::uint32_t(4000));
  p.push_back(0);  // clipping; the 3 padding bytes are not logged
  return p;
}

// sensor_combined with a sync marker and a dropout; with `nested`, a format
// of nested formats and arrays of them.
std::vector<std::uint8_t> ulog(int samples, bool nested) {
  UlogBuilder b;
  b.format(
      "sensor_combined:uint64_t timestamp;float[3] gyro_rad;uint32_t gyro_integral_dt;"
      "int32_t accelerometer_timestamp_relative;float[3] accelerometer_m_s2;uint32_t accelerometer_integral_dt;"
      "uint8_t accelerometer_clipping;uint8_t[3] _padding0;");
  b.info("char[8] ver_hw", "PX4_SITL");
  b.parameter_int("IMU_INTEG_RATE", 250);
  if (nested) {
    b.format("pos:uint64_t timestamp;float x;uint8_t[4] _padding0;");
    b.format("triplet:uint64_t timestamp;pos previous;pos[2] next;");
  }
  b.subscribe(0, 10, "sensor_combined");
  if (nested) b.subscribe(0, 11, "triplet");
  for (int i = 0; i < samples; ++i) {
    b.data(10, sensor_combined(1'000'000 + 4000u * std::uint64_t(i), 0.01f * float(i)));
    if (i == samples / 2) {
      b.sync();
      b.dropout(12);
    }
  }
  if (nested) {
    std::vector<std::uint8_t> t;
    UlogBuilder::put(t, std::uint64_t(2'000'000));
    for (float x : {1.0f, 2.0f, 3.0f}) {
      UlogBuilder::put(t, std::uint64_t(7));
      UlogBuilder::put(t, x);
      t.insert(t.end(), 4, 0);
    }
    b.data(11, t);
  }
  b.log('6', 1'500'000, "Takeoff detected");
  return b.bytes();
}

// IMU of two instances, PARM, MSG, a legacy scaled column (ATT, c), an
// int16[32] array (ISBD), and the partial message every log ends with.
std::vector<std::uint8_t> dataflash() {
  DfBuilder d;
  d.fmt(51, 54, "IMU", "QBffffffIIfBBHH", "TimeUS,I,GyrX,GyrY,GyrZ,AccX,AccY,AccZ,EG,EA,T,GH,AH,GHz,AHz");
  d.fmt(64, 31, "PARM", "QNf", "TimeUS,Name,Value");
  d.fmt(91, 75, "MSG", "QZ", "TimeUS,Message");
  d.fmt(30, 13, "ATT", "Qc", "TimeUS,Roll");
  d.fmt(20, 79, "ISBD", "QHHa", "TimeUS,N,seqno,x");
  std::vector<std::uint8_t> b;
  DfBuilder::put(b, std::uint64_t(1000));
  DfBuilder::fixed(b, "INS_GYRO_FILTER", 16);
  DfBuilder::put(b, 20.0f);
  d.message(64, b);
  b.clear();
  DfBuilder::put(b, std::uint64_t(1000));
  DfBuilder::fixed(b, "ArduCopter V4.1.3", 64);
  d.message(91, b);
  for (int i = 0; i < 4; ++i) {
    for (std::uint8_t inst : {0, 1}) {
      b.clear();
      DfBuilder::put(b, std::uint64_t(2'000'000 + 40'000 * i));
      b.push_back(inst);
      for (float v : {0.01f * float(i), 0.02f, -0.03f, 0.1f, -0.2f, -9.81f}) DfBuilder::put(b, v);
      b.insert(b.end(), 4 + 4, 0);
      DfBuilder::put(b, 35.5f);
      b.push_back(1);
      b.push_back(1);
      DfBuilder::put(b, std::uint16_t(1000));
      DfBuilder::put(b, std::uint16_t(1000));
      d.message(51, b);
    }
  }
  b.clear();
  DfBuilder::put(b, std::uint64_t(3'000'000));
  DfBuilder::put(b, std::int16_t(-1234));
  d.message(30, b);
  b.clear();
  DfBuilder::put(b, std::uint64_t(3'000'000));
  DfBuilder::put(b, std::uint16_t(1));
  DfBuilder::put(b, std::uint16_t(0));
  for (std::int16_t k = 0; k < 32; ++k) DfBuilder::put(b, k);
  d.message(20, b);
  std::vector<std::uint8_t> out = d.bytes;
  for (std::uint8_t x : {0xa3, 0x95, 51, 0x01, 0x02}) out.push_back(x);
  return out;
}

// Stream `s`'s chunk of `n` samples, after the byte fuzz_chunk reads the stream from.
std::vector<std::uint8_t> chunk_seed(int s, std::size_t n) {
  namespace rec = rotorguard::recording;
  const rec::detail::Shape& shape = rec::detail::shape(static_cast<rec::Stream>(s));
  rec::chunk::Columns c(shape.ints, shape.reals, shape.codes);
  for (std::size_t i = 0; i < n; ++i) {
    for (auto& col : c.ints) col.push_back(static_cast<std::int64_t>(1000 + 2000000 * i));
    for (std::size_t k = 0; k < c.reals.size(); ++k) c.reals[k].push_back(0.01 * double(k) * double(i % 7) - 0.02);
    for (auto& col : c.codes) col.push_back(static_cast<std::uint8_t>(i / 3 % 4));
  }
  c.samples = n;
  const std::string blob = rec::chunk::encode(c, shape.exponents);
  std::vector<std::uint8_t> out{static_cast<std::uint8_t>(s)};
  out.insert(out.end(), blob.begin(), blob.end());
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_log_seeds DIR\n");
    return 2;
  }
  try {
    const std::filesystem::path dir(argv[1]);
    write(dir / "fuzz_ulog" / "seed_sensor_combined", ulog(6, false));
    write(dir / "fuzz_ulog" / "seed_nested", ulog(3, true));
    write(dir / "fuzz_dataflash" / "seed_imu_parm_msg", dataflash());
    for (int s = 0; s < 4; ++s) write(dir / "fuzz_chunk" / ("seed_stream_" + std::to_string(s)), chunk_seed(s, 40));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_log_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
