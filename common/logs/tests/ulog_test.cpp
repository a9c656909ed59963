// The ULog reader on files made here byte by byte (the format as PX4's
// specification writes it), on cut and corrupted copies of them, and, where
// ../shared/data is present, on PX4 logs rotorguard did not write.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "logs/ulog.hpp"
#include "logs/tests/builders.hpp"

namespace {

using rotorguard::logs::LogError;
using rotorguard::logs::parse_ulog;
using rotorguard::logs::read_ulog;
using rotorguard::logs::Ulog;
using rotorguard::logs::testing::UlogBuilder;

// PX4's sensor_combined as v1.12 logs it (48 bytes, the last 3 padding, not logged).
constexpr const char* kSensorCombined =
    "sensor_combined:uint64_t timestamp;float[3] gyro_rad;uint32_t gyro_integral_dt;"
    "int32_t accelerometer_timestamp_relative;float[3] accelerometer_m_s2;uint32_t accelerometer_integral_dt;"
    "uint8_t accelerometer_clipping;uint8_t[3] _padding0;";

std::vector<std::uint8_t> sensor_combined(std::uint64_t t, float g0, float a2) {
  std::vector<std::uint8_t> p;
  UlogBuilder::put(p, t);
  for (float g : {g0, 0.5f, -0.25f}) UlogBuilder::put(p, g);
  UlogBuilder::put(p, std::uint32_t(4000));
  UlogBuilder::put(p, std::int32_t(0));
  for (float a : {0.1f, -0.2f, a2}) UlogBuilder::put(p, a);
  UlogBuilder::put(p, std::uint32_t(4000));
  p.push_back(0);  // clipping; the 3 padding bytes are not written
  return p;
}

UlogBuilder flight(int samples) {
  UlogBuilder b;
  b.info("char[40] ver_sw", "a41c356e08c65682e4e5daec58e41a9534fd8b8d");
  b.info("char[9] ver_hw", "PX4_SITL");
  b.format(kSensorCombined);
  b.format("pos:uint64_t timestamp;float x;uint8_t[4] _padding0;");
  b.format("triplet:uint64_t timestamp;pos previous;pos[2] next;");
  b.parameter_int("IMU_INTEG_RATE", 250);
  b.parameter_float("IMU_GYRO_CUTOFF", 40.0f);
  b.subscribe(0, 10, "sensor_combined");
  b.subscribe(0, 11, "triplet");
  for (int i = 0; i < samples; ++i) {
    b.data(10, sensor_combined(1'000'000 + 4000u * std::uint64_t(i), 0.01f * float(i), -9.81f));
    if (i == samples / 2) {
      b.sync();
      b.dropout(12);
    }
  }
  std::vector<std::uint8_t> trip;
  UlogBuilder::put(trip, std::uint64_t(2'000'000));
  for (float x : {1.0f, 2.0f, 3.0f}) {
    UlogBuilder::put(trip, std::uint64_t(7));
    UlogBuilder::put(trip, x);
    trip.insert(trip.end(), 4, 0);
  }
  b.data(11, trip);
  b.log('6', 1'500'000, "Takeoff detected");
  return b;
}

TEST(Ulog, ReadsTopicsFieldsParametersInfoStringsAndDropouts) {
  const UlogBuilder b = flight(100);
  const Ulog u = parse_ulog(b.bytes().data(), b.bytes().size(), "made.ulg");
  EXPECT_EQ(u.version, 1);
  EXPECT_EQ(u.start_us, 1'000'000u);
  EXPECT_EQ(u.info.at("ver_hw"), "PX4_SITL");
  EXPECT_EQ(u.parameter("IMU_INTEG_RATE").value(), 250.0);
  EXPECT_EQ(u.parameter("IMU_GYRO_CUTOFF").value(), 40.0);
  EXPECT_FALSE(u.parameter("NOPE").has_value());
  const auto* sc = u.topic("sensor_combined");
  ASSERT_NE(sc, nullptr);
  EXPECT_EQ(sc->format->size, 48u);
  EXPECT_EQ(sc->format->tail_padding, 3u);
  ASSERT_EQ(sc->count(), 100u);
  EXPECT_EQ(sc->timestamp_us(99), 1'000'000u + 4000u * 99u);
  EXPECT_FLOAT_EQ(static_cast<float>(sc->value(42, "gyro_rad[0]")), 0.42f);
  EXPECT_FLOAT_EQ(static_cast<float>(sc->value(42, "accelerometer_m_s2[2]")), -9.81f);
  EXPECT_EQ(sc->format->field("_padding0"), -1) << "padding is hidden";
  EXPECT_EQ(sc->format->fields[std::size_t(sc->format->field("accelerometer_m_s2[0]"))].offset, 28u);
  EXPECT_THROW((void)sc->value(0, "nope"), std::out_of_range);
  // Nested formats flatten with their padding counted and hidden.
  const auto* tr = u.topic("triplet");
  ASSERT_NE(tr, nullptr);
  EXPECT_EQ(tr->format->size, 8u + 3u * 16u);
  EXPECT_FLOAT_EQ(static_cast<float>(tr->value(0, "next[1].x")), 3.0f);
  EXPECT_FLOAT_EQ(static_cast<float>(tr->value(0, "previous.x")), 1.0f);
  ASSERT_EQ(u.dropouts.size(), 1u);
  EXPECT_EQ(u.dropouts[0].duration_ms, 12u);
  EXPECT_EQ(u.dropouts[0].timestamp_us, 1'000'000u + 4000u * 50u);
  ASSERT_EQ(u.strings.size(), 1u);
  EXPECT_EQ(u.strings[0].text, "Takeoff detected");
  EXPECT_EQ(u.strings[0].level, 6);
  EXPECT_TRUE(u.problems.empty()) << u.problems.front();
}

TEST(Ulog, ForeignAndBrokenFilesAreRefusedWithTheirOffset) {
  const std::vector<std::uint8_t> text = {'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd', '!', '!', '!', '!', '!'};
  try {
    (void)parse_ulog(text.data(), text.size(), "notes.txt");
    FAIL() << "a text file was read as a ULog";
  } catch (const LogError& e) {
    EXPECT_EQ(e.offset(), 0u);
    EXPECT_NE(std::string(e.what()).find("notes.txt: byte 0: not a ULog file"), std::string::npos) << e.what();
  }
  // Cut inside the definitions: nothing to read.
  const UlogBuilder b = flight(10);
  EXPECT_THROW((void)parse_ulog(b.bytes().data(), 100, "cut.ulg"), LogError);
  // A broken format string, at its message's offset.
  UlogBuilder bad;
  const std::size_t at = bad.bytes().size();
  bad.format("no colon here");
  try {
    (void)parse_ulog(bad.bytes().data(), bad.bytes().size(), "bad.ulg");
    FAIL();
  } catch (const LogError& e) {
    EXPECT_EQ(e.offset(), at) << e.what();
  }
  // A cycle of nested formats.
  UlogBuilder cycle;
  cycle.format("a:uint64_t timestamp;b x;");
  cycle.format("b:uint64_t timestamp;a y;");
  cycle.subscribe(0, 1, "a");
  EXPECT_THROW((void)parse_ulog(cycle.bytes().data(), cycle.bytes().size(), "cycle.ulg"), LogError);
  // Arrays of arrays of an empty format: no bytes, but too much work.
  UlogBuilder wide;
  wide.format("e:uint64_t timestamp;");
  wide.format("f:uint64_t timestamp;e[99999] x;");
  wide.format("g:uint64_t timestamp;f[99999] y;");
  wide.subscribe(0, 1, "g");
  EXPECT_THROW((void)parse_ulog(wide.bytes().data(), wide.bytes().size(), "wide.ulg"), LogError);
  // Incompatible flag bits this reader does not know.
  UlogBuilder flags;
  std::vector<std::uint8_t> bytes = flags.bytes();
  bytes[16 + 3 + 8] = 0x02;
  EXPECT_THROW((void)parse_ulog(bytes.data(), bytes.size(), "new.ulg"), LogError);
}

TEST(Ulog, ACutOrCorruptDataSectionKeepsWhatIsWholeAndSaysWhere) {
  const UlogBuilder b = flight(100);
  const std::vector<std::uint8_t>& full = b.bytes();
  // Cut in the middle of a sample: the samples before it, and the offset.
  const std::size_t cut = full.size() - 60;
  const Ulog u = parse_ulog(full.data(), cut, "cut.ulg");
  ASSERT_NE(u.topic("sensor_combined"), nullptr);
  EXPECT_GE(u.topic("sensor_combined")->count(), 97u);
  ASSERT_FALSE(u.problems.empty());
  EXPECT_NE(u.problems[0].find("cut short"), std::string::npos) << u.problems[0];
  // Garbage in the middle (a message type that is no letter): skipped to the
  // next sync marker, the rest read.
  std::vector<std::uint8_t> bad = full;
  std::size_t pos = 16;
  for (int data = 0; data < 10; pos += 3 + std::size_t(bad[pos] | bad[pos + 1] << 8)) data += bad[pos + 2] == 'D';
  for (std::size_t i = pos; i < pos + 30; ++i) bad[i] = 0x00;  // the 10th sample's and the next one's start
  const Ulog c = parse_ulog(bad.data(), bad.size(), "corrupt.ulg");
  ASSERT_NE(c.topic("sensor_combined"), nullptr);
  EXPECT_GT(c.topic("sensor_combined")->count(), 40u);
  EXPECT_LT(c.topic("sensor_combined")->count(), 100u);
  bool resynced = false;
  for (const std::string& p : c.problems) resynced |= p.find("sync marker") != std::string::npos;
  EXPECT_TRUE(resynced) << (c.problems.empty() ? "no problem told" : c.problems[0]);
  // Every truncation of the file is refused or read, never a crash.
  for (std::size_t n = 0; n < full.size(); n += 7) {
    try {
      (void)parse_ulog(full.data(), n, "prefix.ulg");
    } catch (const LogError&) {
    }
  }
}

TEST(Ulog, DataOfAnUnknownIdOrWrongSizeIsCountedAndLeftOut) {
  UlogBuilder b;
  b.format(kSensorCombined);
  b.subscribe(0, 3, "sensor_combined");
  b.data(3, sensor_combined(10, 1.0f, 2.0f));
  b.data(9, sensor_combined(20, 1.0f, 2.0f));  // nobody subscribed id 9
  b.data(3, {1, 2, 3});                         // too short
  b.message('X', {1, 2, 3, 4});                 // a type of a later version
  b.data(3, sensor_combined(30, 1.0f, 2.0f));
  const Ulog u = parse_ulog(b.bytes().data(), b.bytes().size(), "odd.ulg");
  ASSERT_EQ(u.topic("sensor_combined")->count(), 2u);
  EXPECT_EQ(u.topic("sensor_combined")->timestamp_us(1), 30u);
  EXPECT_EQ(u.problems.size(), 3u);
}

// PX4 logs from RflyMAD (../shared/data/px4-rflymad; its README): read
// whole, sensor_combined at 250 Hz with PX4's parameters.
TEST(Ulog, ReadsRealPx4Logs) {
  const std::filesystem::path dir = std::filesystem::path("..") / "shared" / "data" / "px4-rflymad";
  if (!std::filesystem::is_directory(dir)) GTEST_SKIP() << dir << " is absent: real PX4 logs not read";
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".ulg") continue;
    ++files;
    const Ulog u = read_ulog(e.path().string());
    const auto* sc = u.topic("sensor_combined");
    ASSERT_NE(sc, nullptr) << e.path();
    EXPECT_GT(sc->count(), 4000u) << e.path();
    EXPECT_EQ(sc->format->size, 48u);
    const double span_s = 1e-6 * double(sc->timestamp_us(sc->count() - 1) - sc->timestamp_us(0));
    EXPECT_GT(double(sc->count()) / span_s, 150.0) << e.path();
    EXPECT_TRUE(u.parameter("IMU_INTEG_RATE").has_value());
    EXPECT_TRUE(u.parameter("SYS_AUTOSTART").has_value());
    EXPECT_EQ(u.info.count("ver_sw"), 1u);
    // Hover: specific force about -g on z, from the first 200 samples.
    double az = 0.0;
    for (std::size_t i = 0; i < 200; ++i) az += sc->value(i, "accelerometer_m_s2[2]") / 200.0;
    EXPECT_NEAR(az, -9.8, 1.5) << e.path();
  }
  EXPECT_GT(files, 0);
}

}  // namespace
