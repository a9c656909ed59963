// The DataFlash reader on logs made here byte by byte (as AP_Logger writes
// them), on cut and corrupted copies, and, where ../shared/data is present,
// on ArduPilot logs rotorguard did not write.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "logs/dataflash.hpp"
#include "logs/tests/builders.hpp"

namespace {

using rotorguard::logs::Dataflash;
using rotorguard::logs::LogError;
using rotorguard::logs::parse_dataflash;
using rotorguard::logs::read_dataflash;
using rotorguard::logs::testing::DfBuilder;

// IMU as ArduCopter 4.1+ logs it: one type, instance column I.
constexpr std::uint8_t kImu = 51, kParm = 64, kMsg = 91, kRcou = 70, kAtt = 30;

std::vector<std::uint8_t> imu(std::uint64_t t, std::uint8_t instance, float gx, float az) {
  std::vector<std::uint8_t> b;
  DfBuilder::put(b, t);
  b.push_back(instance);
  for (float v : {gx, 0.02f, -0.03f, 0.1f, -0.2f, az}) DfBuilder::put(b, v);
  DfBuilder::put(b, std::uint32_t(0));
  DfBuilder::put(b, std::uint32_t(0));
  DfBuilder::put(b, 35.5f);
  b.push_back(1);
  b.push_back(1);
  DfBuilder::put(b, std::uint16_t(1000));
  DfBuilder::put(b, std::uint16_t(1000));
  return b;
}

std::vector<std::uint8_t> parm(std::uint64_t t, const std::string& name, float v) {
  std::vector<std::uint8_t> b;
  DfBuilder::put(b, t);
  DfBuilder::fixed(b, name, 16);
  DfBuilder::put(b, v);
  return b;
}

DfBuilder flight(int samples) {
  DfBuilder d;
  d.fmt(kImu, 54, "IMU", "QBffffffIIfBBHH", "TimeUS,I,GyrX,GyrY,GyrZ,AccX,AccY,AccZ,EG,EA,T,GH,AH,GHz,AHz");
  d.fmt(kParm, 31, "PARM", "QNf", "TimeUS,Name,Value");
  d.fmt(kMsg, 75, "MSG", "QZ", "TimeUS,Message");
  d.message(kParm, parm(1000, "INS_GYRO_FILTER", 20.0f));
  d.message(kParm, parm(1000, "SERVO1_FUNCTION", 33.0f));
  std::vector<std::uint8_t> m;
  DfBuilder::put(m, std::uint64_t(1000));
  DfBuilder::fixed(m, "ArduCopter V4.1.3 (2fb939a1)", 64);
  d.message(kMsg, m);
  for (int i = 0; i < samples; ++i) {
    const std::uint64_t t = 2'000'000 + 40'000u * std::uint64_t(i);
    d.message(kImu, imu(t, 0, 0.01f * float(i), -9.81f));
    d.message(kImu, imu(t, 1, 0.01f * float(i), -9.80f));
    if (i == samples / 2) {
      // Defined in the middle of the log, as ArduPilot does for some types;
      // RCOU's PWM in H and ATT's legacy centidegrees (c).
      d.fmt(kRcou, 15, "RCOU", "QHH", "TimeUS,C1,C2");
      d.fmt(kAtt, 13, "ATT", "Qc", "TimeUS,Roll");
      std::vector<std::uint8_t> r;
      DfBuilder::put(r, t);
      DfBuilder::put(r, std::uint16_t(1500));
      DfBuilder::put(r, std::uint16_t(1000));
      d.message(kRcou, r);
      std::vector<std::uint8_t> a;
      DfBuilder::put(a, t);
      DfBuilder::put(a, std::int16_t(-1234));
      d.message(kAtt, a);
      d.message(kParm, parm(t, "SERVO1_FUNCTION", 1.0f));
      d.message(kParm, parm(t + 1, "SERVO1_FUNCTION", 1.0f));  // logged twice: one change
    }
  }
  return d;
}

TEST(Dataflash, ReadsMessagesByTheFilesOwnFormats) {
  const DfBuilder b = flight(50);
  const Dataflash d = parse_dataflash(b.bytes.data(), b.bytes.size(), "made.bin");
  const auto* imu = d.find("IMU");
  ASSERT_NE(imu, nullptr);
  ASSERT_EQ(imu->count(), 100u);
  EXPECT_EQ(imu->time_us(2), 2'040'000u);
  EXPECT_EQ(imu->value(3, "I"), 1.0);
  EXPECT_FLOAT_EQ(static_cast<float>(imu->value(10, "GyrX")), 0.05f);
  EXPECT_FLOAT_EQ(static_cast<float>(imu->value(1, "AccZ")), -9.80f);
  EXPECT_THROW((void)imu->value(0, "Nope"), std::out_of_range);
  ASSERT_NE(d.find("RCOU"), nullptr);
  EXPECT_EQ(d.find("RCOU")->value(0, "C1"), 1500.0);
  EXPECT_NEAR(d.find("ATT")->value(0, "Roll"), -12.34, 1e-9);  // centidegrees, scaled once
  EXPECT_EQ(d.parameter("INS_GYRO_FILTER").value(), 20.0);
  EXPECT_EQ(d.parameter("SERVO1_FUNCTION").value(), 33.0);
  ASSERT_EQ(d.parameter_changes.size(), 1u);
  EXPECT_EQ(d.parameter_changes[0].name, "SERVO1_FUNCTION");
  EXPECT_EQ(d.parameter_changes[0].value, 1.0);
  EXPECT_EQ(d.parameter_changes[0].time_us, 3'000'000u);
  ASSERT_EQ(d.messages.size(), 1u);
  EXPECT_EQ(d.messages[0].text, "ArduCopter V4.1.3 (2fb939a1)");
  EXPECT_TRUE(d.problems.empty()) << d.problems.front();
}

TEST(Dataflash, ACutTailOrGarbageIsSurvivedAndToldWithItsOffset) {
  const DfBuilder b = flight(50);
  // Every log ends mid-message.
  const Dataflash cut = parse_dataflash(b.bytes.data(), b.bytes.size() - 20, "cut.bin");
  EXPECT_EQ(cut.find("IMU")->count(), 99u);
  ASSERT_EQ(cut.problems.size(), 1u);
  EXPECT_NE(cut.problems[0].find("partial IMU message"), std::string::npos) << cut.problems[0];
  // Garbage between two messages, with a false IMU header in it: skipped to
  // the next header that another one follows.
  std::vector<std::uint8_t> bad = b.bytes;
  const std::size_t at = 4 * 89 + 2 * 31 + 75 + 5 * 54;  // after the FMTs, PARMs, MSG and 5 IMU
  ASSERT_EQ(bad[at], 0xa3);
  const std::vector<std::uint8_t> junk = {0x00, 0xa3, 0x95, kImu, 0x11, 0x22, 0x33, 0x44};
  bad.insert(bad.begin() + std::ptrdiff_t(at), junk.begin(), junk.end());
  const Dataflash c = parse_dataflash(bad.data(), bad.size(), "junk.bin");
  EXPECT_EQ(c.find("IMU")->count(), 100u);
  EXPECT_EQ(c.skipped_bytes, 8u);
  ASSERT_EQ(c.problems.size(), 1u);
  EXPECT_EQ(c.problems[0], "byte " + std::to_string(at) + ": 8 bytes that are no message, skipped");
  // Every prefix: read or refused, never a crash.
  for (std::size_t n = 0; n < b.bytes.size(); n += 11) {
    try {
      (void)parse_dataflash(b.bytes.data(), n, "prefix.bin");
    } catch (const LogError&) {
    }
  }
}

TEST(Dataflash, ForeignFilesAndBadFormatsAreRefusedOrSkipped) {
  const std::string text = "TimeUS,GyrX\n1,2\n";
  try {
    (void)parse_dataflash(reinterpret_cast<const std::uint8_t*>(text.data()), text.size(), "imu.csv");
    FAIL() << "a CSV was read as DataFlash";
  } catch (const LogError& e) {
    EXPECT_EQ(e.offset(), 0u);
    EXPECT_NE(std::string(e.what()).find("imu.csv: byte 0: not a DataFlash log"), std::string::npos) << e.what();
  }
  // FMT messages only: nothing to read.
  DfBuilder only;
  EXPECT_THROW((void)parse_dataflash(only.bytes.data(), only.bytes.size(), "empty.bin"), LogError);
  // A header, then mostly noise.
  std::vector<std::uint8_t> noise = flight(2).bytes;
  noise.insert(noise.end(), 10000, 0x5a);
  EXPECT_THROW((void)parse_dataflash(noise.data(), noise.size(), "noise.bin"), LogError);
  // A FMT whose length contradicts its format: its messages are skipped, the rest read.
  DfBuilder b = flight(3);
  b.fmt(99, 20, "BAD", "Qf", "TimeUS,X");  // 3 + 12 = 15, not 20
  b.message(99, std::vector<std::uint8_t>(17, 0));
  b.message(kImu, imu(9'000'000, 0, 0.0f, -9.81f));
  const Dataflash d = parse_dataflash(b.bytes.data(), b.bytes.size(), "badfmt.bin");
  EXPECT_EQ(d.find("BAD"), nullptr);
  EXPECT_EQ(d.find("IMU")->count(), 7u);
  bool told = false;
  for (const auto& p : d.problems) told |= p.find("FMT of 'BAD'") != std::string::npos;
  EXPECT_TRUE(told);
  // A FMT of no columns (length 3: bodies of no bytes, which the fuzzer found
  // divided by zero): its messages are skipped, the rest read.
  DfBuilder e = flight(3);
  e.fmt(98, 3, "NONE", "", "");
  e.message(98, {});
  e.message(98, {});
  e.message(kImu, imu(9'000'000, 0, 0.0f, -9.81f));
  const Dataflash z = parse_dataflash(e.bytes.data(), e.bytes.size(), "nocolumns.bin");
  EXPECT_EQ(z.find("NONE"), nullptr);
  EXPECT_EQ(z.find("IMU")->count(), 7u);
  told = false;
  for (const auto& p : z.problems) told |= p.find("FMT of 'NONE' (type 98) has no columns") != std::string::npos;
  EXPECT_TRUE(told);
}

// ArduPilot logs from ../shared/data/ardupilot-rrc (its README).
TEST(Dataflash, ReadsRealArdupilotLogs) {
  const std::filesystem::path dir = std::filesystem::path("..") / "shared" / "data" / "ardupilot-rrc";
  if (!std::filesystem::is_directory(dir)) GTEST_SKIP() << dir << " is absent: real ArduPilot logs not read";
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".bin") continue;
    ++files;
    const Dataflash d = read_dataflash(e.path().string());
    const auto* imu = d.find("IMU");
    ASSERT_NE(imu, nullptr) << e.path();
    EXPECT_GT(imu->count(), 1000u);
    EXPECT_GE(imu->format->column("I"), 0);
    EXPECT_NE(d.find("RCOU"), nullptr);
    EXPECT_EQ(d.parameter("INS_GYRO_FILTER").value_or(-1), 20.0) << e.path();
    ASSERT_FALSE(d.messages.empty());
    EXPECT_EQ(d.messages[0].text.rfind("ArduCopter V4.", 0), 0u) << d.messages[0].text;
    EXPECT_EQ(d.skipped_bytes, 0u) << e.path();
    double az = 0.0;
    for (std::size_t i = 0; i < 100; ++i) az += imu->value(i, "AccZ") / 100.0;
    EXPECT_NEAR(az, -9.8, 1.0) << e.path();
  }
  EXPECT_GT(files, 0);
}

}  // namespace
