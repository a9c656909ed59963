// rotorguard-import on logs made here (a PX4 ULog with a rotor failure and a
// dropout, an ArduPilot DataFlash log, a CSV in FLU), through the recording
// and back out of it as the trainer and evaluator read it; the binary's
// refusals; and, where ../shared/data is present, PX4 and ArduPilot logs
// rotorguard did not write.
#include <gtest/gtest.h>

#include <SQLiteCpp/SQLiteCpp.h>

#include <algorithm>
#include <random>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "dataset/dataset.hpp"
#include "import/import.hpp"
#include "logs/ulog.hpp"
#include "recording/recording.hpp"
#include "logs/tests/builders.hpp"
#include "process.hpp"

namespace rotorguard::import {
namespace {

using logs::testing::DfBuilder;
using logs::testing::UlogBuilder;
using rotorguard::testing::ExitStatus;
using rotorguard::testing::TempDir;

void write(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

// 4 s of PX4 sensor_combined at 250 Hz from 10 s since boot, a 100 ms dropout
// at 11 s, motor outputs at 50 Hz; gyro x steps to 2 rad/s at 12 s.
std::vector<std::uint8_t> px4_log() {
  UlogBuilder b(10'000'000);
  b.info("char[9] ver_hw", "PX4_SITL");
  b.format(
      "sensor_combined:uint64_t timestamp;float[3] gyro_rad;uint32_t gyro_integral_dt;"
      "int32_t accelerometer_timestamp_relative;float[3] accelerometer_m_s2;uint32_t accelerometer_integral_dt;"
      "uint8_t accelerometer_clipping;uint8_t[3] _padding0;");
  b.format("actuator_outputs:uint64_t timestamp;uint32_t noutputs;float[16] output;uint8_t[4] _padding0;");
  b.format("vehicle_land_detected:uint64_t timestamp;bool freefall;bool ground_contact;bool maybe_landed;bool landed;"
           "uint8_t[4] _padding0;");
  b.format("vehicle_status:uint64_t timestamp;uint8_t arming_state;uint8_t nav_state;uint8_t[6] _padding0;");
  b.parameter_int("IMU_INTEG_RATE", 250);
  b.parameter_int("SYS_AUTOSTART", 4001);
  b.parameter_float("IMU_GYRO_CUTOFF", 40.0f);
  b.subscribe(0, 1, "sensor_combined");
  b.subscribe(0, 2, "actuator_outputs");
  b.subscribe(0, 3, "vehicle_land_detected");
  b.subscribe(0, 4, "vehicle_status");
  // Armed at 10.2 s, off the ground at 10.5 s (landed reported once a second before).
  for (const auto& [t, landed] : {std::pair{10'000'000ull, 1}, {10'500'000ull, 0}, {11'500'000ull, 0}}) {
    std::vector<std::uint8_t> p;
    UlogBuilder::put(p, std::uint64_t(t));
    for (int k = 0; k < 4; ++k) p.push_back(static_cast<std::uint8_t>(k == 0 ? 0 : landed));
    b.data(3, p);
  }
  for (const auto& [t, arming] : {std::pair{10'000'000ull, 1}, {10'200'000ull, 2}, {11'000'000ull, 2}}) {
    std::vector<std::uint8_t> p;
    UlogBuilder::put(p, std::uint64_t(t));
    p.push_back(static_cast<std::uint8_t>(arming));
    p.push_back(14);
    b.data(4, p);
  }
  b.log('6', 10'200'000, "[commander] Armed by external command");
  for (int i = 0; i < 1000; ++i) {
    const std::uint64_t t = 10'000'000 + 4000u * std::uint64_t(i);
    if (t > 11'000'000 && t <= 11'100'000) {
      if (t == 11'004'000) b.dropout(100);
      continue;
    }
    std::vector<std::uint8_t> p;
    UlogBuilder::put(p, t);
    for (float g : {t >= 12'000'000 ? 2.0f : 0.0f, 0.1f, -0.1f}) UlogBuilder::put(p, g);
    UlogBuilder::put(p, std::uint32_t(4000));
    UlogBuilder::put(p, std::int32_t(0));
    for (float a : {0.0f, 0.0f, -9.81f}) UlogBuilder::put(p, a);
    UlogBuilder::put(p, std::uint32_t(4000));
    p.push_back(0);
    b.data(1, p);
    if (i % 5 == 0) {
      std::vector<std::uint8_t> o;
      UlogBuilder::put(o, t);
      UlogBuilder::put(o, std::uint32_t(4));
      for (int k = 0; k < 16; ++k) UlogBuilder::put(o, k < 4 ? 1500.0f : 900.0f);
      b.data(2, o);
    }
  }
  return b.bytes();
}

TEST(Import, APx4LogBecomesALabelledFlightWithItsGapsAndMeta) {
  TempDir dir;
  const std::string ulg = dir.path("crash.ulg");
  write(ulg, px4_log());
  ImportedLog log = from_ulog(ulg);
  EXPECT_EQ(log.imu.size(), 975u);
  EXPECT_NEAR(log.median_rate_hz, 250.0, 1e-6);
  ASSERT_EQ(log.gaps.size(), 2u);  // the 104 ms step, and the logger's dropout
  EXPECT_NE(log.gaps[0].why.find("log gap"), std::string::npos);
  EXPECT_NE(log.gaps[1].why.find("dropout"), std::string::npos);
  EXPECT_EQ(log.meta.at("param_IMU_INTEG_RATE"), "250");
  EXPECT_EQ(log.meta.at("airframe"), "PX4 SYS_AUTOSTART 4001");
  ASSERT_EQ(log.commands.size(), 195u);
  EXPECT_DOUBLE_EQ(log.commands[0].u[0], 0.5);
  // Its events: where it starts, arming, the take-off, the message.
  std::vector<std::string> events;
  for (const EventRow& e : log.events) events.push_back(std::to_string(e.stamp_ns / 1'000'000) + " " + e.kind + " " + e.detail);
  EXPECT_EQ(events, (std::vector<std::string>{"10000 spawned landed", "10200 armed PX4 vehicle_status",
                                              "10200 message [6] [commander] Armed by external command",
                                              "10500 took_off PX4 vehicle_land_detected"}));
  log.label = Label{false, 5, 1, 1.0, 12.0};  // rotor 1 failure at 12 s since boot
  const std::string rec = dir.path("crash.sqlite");
  write_recording(rec, {log}, "test");
  EXPECT_THROW(write_recording(rec, {log}, "test"), std::runtime_error) << "never overwritten";

  // As the trainer and evaluator read it.
  dataset::WindowSpec spec;
  spec.window = 16;
  const dataset::Recording r = dataset::load(rec, spec);
  ASSERT_EQ(r.flights.size(), 1u);
  const dataset::Flight& f = r.flights[0];
  EXPECT_NEAR(r.imu_rate_hz, 250.0, 1e-6);
  EXPECT_EQ(f.label, 1 + 0 * 5 + 4);  // rotor 1 failure
  EXPECT_NEAR(f.onset_s, 12.0, 1e-9);
  ASSERT_EQ(f.truth.size(), 975u);
  std::size_t faulty = 0;
  for (std::size_t i = 0; i < f.truth.size(); ++i) {
    const bool after = f.stamp_ns[i] >= 12'000'000'000u;
    EXPECT_EQ(f.truth[i] != 0, after) << i;
    faulty += after;
  }
  EXPECT_EQ(faulty, 500u);
  SQLite::Database db(rec);
  recording::expand_streams(db);
  EXPECT_EQ(db.execAndGet("SELECT count(*) FROM gaps WHERE flight=1").getInt(), 2);
  EXPECT_EQ(db.execAndGet("SELECT count(*) FROM motor_command WHERE flight=1").getInt(), 195);
  EXPECT_EQ(db.execAndGet("SELECT label FROM flights").getString(), "rotor 1 failure");
  EXPECT_EQ(db.execAndGet("SELECT outcome FROM flights").getString(), "finished");
  EXPECT_NEAR(db.execAndGet("SELECT end_time FROM flights").getDouble(), 13.996, 1e-9);
  EXPECT_EQ(db.execAndGet("SELECT value FROM meta WHERE key='flight 1 param_IMU_GYRO_CUTOFF'").getString(), "40");
  EXPECT_EQ(db.execAndGet("SELECT value FROM meta WHERE key='complete'").getString(), "1");
  EXPECT_EQ(db.execAndGet("SELECT count(*) FROM events WHERE flight=1 AND kind='message'").getInt(), 1);
  // The flight phase as the arm gate reads it (rotorguard-eval).
  EXPECT_EQ(f.phases, (std::vector<std::pair<std::uint64_t, bool>>{{10'000'000'000u, false}, {10'500'000'000u, true}}));
}

// Without sensor_combined: vehicle_imu's delta angle and velocity over their
// intervals, or sensor_gyro with sensor_accel interpolated at its stamps.
TEST(Import, APx4LogWithVehicleImuOrSensorGyroAndAccel) {
  TempDir dir;
  {
    UlogBuilder b(2'000'000);
    b.format("vehicle_imu:uint64_t timestamp;uint64_t timestamp_sample;uint32_t accel_device_id;uint32_t gyro_device_id;"
             "float[3] delta_angle;float[3] delta_velocity;uint16_t delta_angle_dt;uint16_t delta_velocity_dt;"
             "uint8_t delta_angle_clipping;uint8_t delta_velocity_clipping;uint8_t accel_calibration_count;"
             "uint8_t gyro_calibration_count;");
    b.subscribe(0, 1, "vehicle_imu");
    for (int i = 0; i < 200; ++i) {
      std::vector<std::uint8_t> p;
      const std::uint64_t t = 2'000'000 + 4000u * std::uint64_t(i);
      UlogBuilder::put(p, t + 300);
      UlogBuilder::put(p, t);
      UlogBuilder::put(p, std::uint32_t(1)), UlogBuilder::put(p, std::uint32_t(2));
      for (float v : {0.004f, 0.0f, -0.002f}) UlogBuilder::put(p, v);          // 1, 0, -0.5 rad/s over 4 ms
      for (float v : {0.0f, 0.0f, -0.03924f}) UlogBuilder::put(p, v);          // -9.81 m/s^2
      UlogBuilder::put(p, std::uint16_t(4000)), UlogBuilder::put(p, std::uint16_t(4000));
      p.insert(p.end(), 4, 0);
      b.data(1, p);
    }
    write(dir.path("vimu.ulg"), b.bytes());
  }
  const ImportedLog v = from_ulog(dir.path("vimu.ulg"));
  ASSERT_EQ(v.imu.size(), 200u);
  EXPECT_EQ(v.imu[1].stamp_ns, 2'004'000'000u) << "timestamp_sample";
  EXPECT_NEAR(v.imu[5].gyro[0], 1.0, 1e-6);
  EXPECT_NEAR(v.imu[5].gyro[2], -0.5, 1e-6);
  EXPECT_NEAR(v.imu[5].force[2], -9.81, 1e-5);
  EXPECT_NE(v.meta.at("imu_topic").find("vehicle_imu"), std::string::npos);
  {
    // A gyro at 500 Hz and an accelerometer at 250 Hz whose z ramps 1 m/s^2 per 4 ms.
    UlogBuilder b(1'000'000);
    b.format("sensor_gyro:uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;float x;float y;float z;"
             "float temperature;uint32_t error_count;");
    b.format("sensor_accel:uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;float x;float y;float z;"
             "float temperature;uint32_t error_count;");
    b.subscribe(0, 1, "sensor_gyro");
    b.subscribe(0, 2, "sensor_accel");
    for (int i = 0; i < 400; ++i) {
      const std::uint64_t t = 1'000'000 + 2000u * std::uint64_t(i);
      std::vector<std::uint8_t> p;
      UlogBuilder::put(p, t), UlogBuilder::put(p, t), UlogBuilder::put(p, std::uint32_t(1));
      for (float x : {0.1f, 0.2f, 0.3f}) UlogBuilder::put(p, x);
      UlogBuilder::put(p, 40.0f), UlogBuilder::put(p, std::uint32_t(0));
      b.data(1, p);
      if (i % 2 == 0) {
        std::vector<std::uint8_t> a;
        UlogBuilder::put(a, t), UlogBuilder::put(a, t), UlogBuilder::put(a, std::uint32_t(2));
        for (float x : {0.0f, 0.0f, -9.81f + float(i / 2)}) UlogBuilder::put(a, x);
        UlogBuilder::put(a, 40.0f), UlogBuilder::put(a, std::uint32_t(0));
        b.data(2, a);
      }
    }
    write(dir.path("raw.ulg"), b.bytes());
  }
  const ImportedLog r = from_ulog(dir.path("raw.ulg"));
  ASSERT_EQ(r.imu.size(), 398u) << "the last two gyro samples have no accelerometer sample after them";
  EXPECT_NEAR(r.median_rate_hz, 500.0, 1e-6);
  EXPECT_NEAR(r.imu[3].gyro[1], 0.2, 1e-6);
  EXPECT_NEAR(r.imu[3].force[2], -9.81 + 1.5, 1e-5) << "halfway between the accelerometer's samples 1 and 2";
  EXPECT_NE(r.meta.at("imu_topic").find("sensor_gyro"), std::string::npos);
  // Neither: refused, naming what it looked for.
  UlogBuilder none(1'000'000);
  none.format("cpuload:uint64_t timestamp;float load;");
  write(dir.path("none.ulg"), none.bytes());
  try {
    (void)from_ulog(dir.path("none.ulg"));
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("neither sensor_combined, vehicle_imu nor sensor_gyro"), std::string::npos) << e.what();
  }
}

TEST(Import, ResamplingPutsTheStreamOnAGridAndSaysSo) {
  TempDir dir;
  const std::string ulg = dir.path("a.ulg");
  write(ulg, px4_log());
  ImportedLog log = from_ulog(ulg);
  const std::size_t made = resample(log, 500.0);
  EXPECT_GT(made, 900u);
  EXPECT_NEAR(median_rate(log.imu), 500.0, 1e-6);
  // None across the gap, every step one period otherwise.
  for (std::size_t i = 1; i < log.imu.size(); ++i) {
    const auto step = log.imu[i].stamp_ns - log.imu[i - 1].stamp_ns;
    EXPECT_TRUE(step == 2'000'000 || step > 90'000'000) << i << ": " << step;
  }
  // Interpolated between 0 and 2 rad/s around the step at 12 s.
  const auto mid = std::find_if(log.imu.begin(), log.imu.end(),
                                [](const ImuRow& r) { return r.stamp_ns == 11'998'000'000u; });
  ASSERT_NE(mid, log.imu.end());
  EXPECT_NEAR(mid->gyro[0], 1.0, 1e-6);
  EXPECT_NE(log.meta.at("resampled").find("at 500.00 Hz"), std::string::npos) << log.meta.at("resampled");
}

// ArduPilot's batch sampler: per sensor, an ISBH announcing smp_cnt samples
// from SampleUS at smp_rate, raw int16 / mul; ISBD chunks of 32. Two bursts of
// 64 samples at 1 kHz each of gyro and accelerometer (its clock 0.5 ms
// behind), 1 s apart; the IMU messages at 25 Hz beside them.
TEST(Import, TheBatchSamplersIsbhIsbdGiveTheHighRateImu) {
  TempDir dir;
  DfBuilder d;
  d.fmt(51, 54, "IMU", "QBffffffIIfBBHH", "TimeUS,I,GyrX,GyrY,GyrZ,AccX,AccY,AccZ,EG,EA,T,GH,AH,GHz,AHz");
  d.fmt(90, 31, "ISBH", "QHBBHHQf", "TimeUS,N,type,instance,mul,smp_cnt,SampleUS,smp_rate");
  d.fmt(91, 207, "ISBD", "QHHaaa", "TimeUS,N,seqno,x,y,z");
  for (int i = 0; i < 60; ++i) {
    std::vector<std::uint8_t> b;
    DfBuilder::put(b, std::uint64_t(5'000'000 + 40'000 * i));
    b.push_back(0);
    for (float v : {0.0f, 0.0f, 0.0f, 0.0f, 0.0f, -9.81f}) DfBuilder::put(b, v);
    b.insert(b.end(), 18, 0);
    d.message(51, b);
  }
  std::uint16_t n = 0;
  for (int burst = 0; burst < 2; ++burst) {
    for (std::uint8_t type : {1, 0}) {  // gyro, then accelerometer
      const std::uint64_t start_us = 6'000'000 + 1'000'000 * std::uint64_t(burst) + (type == 0 ? 0 : 500);
      const std::uint16_t mul = type == 1 ? 1000 : 100;  // 1 mrad/s, 0.01 m/s^2 per count
      std::vector<std::uint8_t> h;
      DfBuilder::put(h, start_us);
      DfBuilder::put(h, n);
      h.push_back(type);
      h.push_back(0);
      DfBuilder::put(h, mul);
      DfBuilder::put(h, std::uint16_t(64));
      DfBuilder::put(h, start_us);
      DfBuilder::put(h, 1000.0f);
      d.message(90, h);
      for (std::uint16_t chunk = 0; chunk < 2; ++chunk) {
        std::vector<std::uint8_t> c;
        DfBuilder::put(c, start_us + 100'000);
        DfBuilder::put(c, n);
        DfBuilder::put(c, chunk);
        for (int axis = 0; axis < 3; ++axis) {
          for (int k = 0; k < 32; ++k) {
            const int j = chunk * 32 + k;  // x: the sample index; y: -j; z: 7 (gyro) or -981 (accel)
            const int v = axis == 0 ? j : axis == 1 ? -j : (type == 1 ? 7 : -981);
            DfBuilder::put(c, std::int16_t(v));
          }
        }
        d.message(91, c);
      }
      ++n;
    }
  }
  const std::string path = dir.path("batch.bin");
  write(path, d.bytes);
  const ImportedLog messages = from_dataflash(path, 0);
  EXPECT_EQ(messages.imu.size(), 60u);
  EXPECT_NE(messages.meta.at("reader_note_batch").find("--dataflash-imu batch"), std::string::npos);
  const ImportedLog a = from_dataflash(path, 0, true);
  // Each burst: the gyro's 64 samples at 1 kHz from 6.0005 s; the last has no
  // accelerometer sample after it within the burst: 63 per burst.
  ASSERT_EQ(a.imu.size(), 126u);
  EXPECT_EQ(a.imu[0].stamp_ns, 6'000'500'000u);
  EXPECT_EQ(a.imu[1].stamp_ns, 6'001'500'000u);
  EXPECT_EQ(a.imu[63].stamp_ns, 7'000'500'000u);
  EXPECT_DOUBLE_EQ(a.imu[10].gyro[0], 0.010);
  EXPECT_DOUBLE_EQ(a.imu[10].gyro[1], -0.010);
  EXPECT_DOUBLE_EQ(a.imu[10].gyro[2], 0.007);
  // The accelerometer half a sample earlier: halfway between its samples 10 and 11.
  EXPECT_NEAR(a.imu[10].force[0], 0.105, 1e-12);
  EXPECT_NEAR(a.imu[10].force[2], -9.81, 1e-12);
  EXPECT_NEAR(a.median_rate_hz, 1000.0, 1e-6);
  EXPECT_NE(a.meta.at("imu_topic").find("ISBH/ISBD"), std::string::npos);
  // The second burst a second later: a gap, not an interpolation across it.
  ASSERT_FALSE(a.gaps.empty());
  EXPECT_EQ(a.gaps.front().before_ns, 6'062'500'000u);
  EXPECT_THROW(from_dataflash(path, 1, true), std::runtime_error);  // no batch of instance 1
}

TEST(Import, ADataflashLogAndAFluCsv) {
  TempDir dir;
  DfBuilder d;
  d.fmt(51, 54, "IMU", "QBffffffIIfBBHH", "TimeUS,I,GyrX,GyrY,GyrZ,AccX,AccY,AccZ,EG,EA,T,GH,AH,GHz,AHz");
  d.fmt(70, 19, "RCOU", "QHHHH", "TimeUS,C1,C2,C3,C4");
  d.fmt(71, 12, "EV", "QB", "TimeUS,Id");
  d.fmt(72, 18, "ARM", "QbIbB", "TimeUS,ArmState,ArmChecks,Forced,Method");
  d.fmt(73, 75, "MSG", "QZ", "TimeUS,Message");
  const auto ev = [&](std::uint64_t t, std::uint8_t id) {
    std::vector<std::uint8_t> b;
    DfBuilder::put(b, t);
    b.push_back(id);
    d.message(71, b);
  };
  const auto arm = [&](std::uint64_t t, std::int8_t state) {
    std::vector<std::uint8_t> b;
    DfBuilder::put(b, t);
    b.push_back(static_cast<std::uint8_t>(state));
    DfBuilder::put(b, std::uint32_t(0));
    b.push_back(0);
    b.push_back(0);
    d.message(72, b);
  };
  {
    std::vector<std::uint8_t> b;
    DfBuilder::put(b, std::uint64_t(5'000'000));
    DfBuilder::fixed(b, "ArduCopter V4.5.0 (test)", 64);
    d.message(73, b);
  }
  arm(5'100'000, 1);
  ev(6'000'000, 28);   // NOT_LANDED
  ev(8'000'000, 18);   // LAND_COMPLETE
  arm(8'500'000, 0);
  for (int i = 0; i < 100; ++i) {
    for (std::uint8_t inst : {0, 1}) {
      std::vector<std::uint8_t> b;
      DfBuilder::put(b, std::uint64_t(5'000'000 + 40'000 * i));
      b.push_back(inst);
      for (float v : {inst == 0 ? 0.5f : 9.0f, 0.0f, 0.0f, 0.0f, 0.0f, -9.81f}) DfBuilder::put(b, v);
      b.insert(b.end(), 4 + 4 + 4 + 1 + 1 + 2 + 2, 0);
      d.message(51, b);
    }
    std::vector<std::uint8_t> r;
    DfBuilder::put(r, std::uint64_t(5'000'000 + 40'000 * i));
    for (std::uint16_t c : {1000, 1250, 1500, 2000}) DfBuilder::put(r, c);
    d.message(70, r);
  }
  const std::string bin_path = dir.path("flight.bin");
  write(bin_path, d.bytes);
  const ImportedLog a = from_dataflash(bin_path, 0);
  ASSERT_EQ(a.imu.size(), 100u);
  EXPECT_DOUBLE_EQ(a.imu[3].gyro[0], 0.5) << "instance 0 only";
  EXPECT_NEAR(a.median_rate_hz, 25.0, 1e-9);
  ASSERT_EQ(a.commands.size(), 100u);
  EXPECT_DOUBLE_EQ(a.commands[0].u[1], 0.25);
  std::vector<std::string> events;
  for (const EventRow& e : a.events) events.push_back(std::to_string(e.stamp_ns / 1'000'000) + " " + e.kind + " " + e.detail);
  EXPECT_EQ(events, (std::vector<std::string>{"5000 spawned landed", "5000 message ArduCopter V4.5.0 (test)",
                                              "5100 armed ArduPilot ARM", "6000 took_off ArduPilot EV",
                                              "8000 landed ArduPilot EV", "8500 disarmed ArduPilot ARM"}));
  EXPECT_EQ(a.meta.at("firmware"), "ArduCopter V4.5.0 (test)");
  EXPECT_DOUBLE_EQ(from_dataflash(bin_path, 1).imu[0].gyro[0], 9.0);
  EXPECT_THROW(from_dataflash(bin_path, 2), std::runtime_error);

  // A CSV in FLU, time in ms: y and z change sign.
  const std::string csv = dir.file("imu.csv", "t,gx,gy,gz,ax,ay,az\n0,0.1,0.2,0.3,1,2,9.81\n2,0.1,0.2,0.3,1,2,9.81\n4,0.1,0.2,0.3,1,2,9.81\n");
  const ImportedLog c = from_csv(csv, parse_csv_map("time=t,time_unit=ms,gyro_x=gx,gyro_y=gy,gyro_z=gz,accel_x=ax,"
                                                    "accel_y=ay,accel_z=az,frame=flu"));
  ASSERT_EQ(c.imu.size(), 3u);
  EXPECT_EQ(c.imu[1].stamp_ns, 2'000'000u);
  EXPECT_DOUBLE_EQ(c.imu[0].gyro[1], -0.2);
  EXPECT_DOUBLE_EQ(c.imu[0].force[2], -9.81);
  EXPECT_NEAR(c.median_rate_hz, 500.0, 1e-9);
  // Bad CSVs name file:line and the column.
  const std::string bad = dir.file("bad.csv", "t,gx,gy,gz,ax,ay,az\n0,0.1,0.2,0.3,1,2,9.81\n2,0.1,oops,0.3,1,2,9.81\n");
  try {
    (void)from_csv(bad, parse_csv_map("time=t,gyro_x=gx,gyro_y=gy,gyro_z=gz,accel_x=ax,accel_y=ay,accel_z=az"));
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:3: column 'gy': 'oops' is not a finite number"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(from_csv(bad, CsvMap{}), std::runtime_error);  // no column 'time'
  EXPECT_THROW(parse_csv_map("gyro_w=x"), std::runtime_error);
}

TEST(Import, LabelsAreValidatedWithFileLineAndKey) {
  TempDir dir;
  const std::string good = dir.file("labels.yaml", "a.ulg: {condition: failure, rotor: 2, onset: 34.2}\nb.bin: nominal\n");
  const auto l = load_labels(good);
  ASSERT_EQ(l.size(), 2u);
  EXPECT_FALSE(l.at("a.ulg").nominal);
  EXPECT_EQ(l.at("a.ulg").condition, 5);
  EXPECT_EQ(l.at("a.ulg").rotor, 2);
  EXPECT_DOUBLE_EQ(l.at("a.ulg").severity, 1.0);
  EXPECT_TRUE(l.at("b.bin").nominal);
  const std::string bad = dir.file("bad.yaml", "a.ulg: nominal\nb.ulg:\n  condition: failure\n  rotor: 5\n  onset: 1\n");
  try {
    (void)load_labels(bad);
    FAIL();
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml:4"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("rotor"), std::string::npos) << e.what();
  }
}

ExitStatus run_import(const TempDir& dir, std::vector<std::string> args, std::string* log) {
  return rotorguard::testing::run_tool(dir, "rotorguard-import", std::move(args), log);
}

TEST(ImportBinary, ImportsOrRefusesNamingTheByteAndLeavesNoFile) {
  TempDir dir;
  const std::string ulg = dir.path("crash.ulg");
  write(ulg, px4_log());
  const std::string labels = dir.file("labels.yaml", "crash.ulg: {condition: failure, rotor: 1, onset: 12.0}\n");
  std::string log;
  const std::string rec = dir.path("out.sqlite");
  ExitStatus st = run_import(dir, {"--format", "ulog", ulg, "--labels", labels, "--out", rec}, &log);
  EXPECT_EQ(st.code, 0) << log;
  EXPECT_NE(log.find("975 IMU samples at a median 250.00 Hz"), std::string::npos) << log;
  EXPECT_TRUE(std::filesystem::exists(rec));
  // A DataFlash file given as ULog: refused at byte 0, nothing written.
  std::vector<std::uint8_t> df = DfBuilder().bytes;
  const std::string fake = dir.path("fake.ulg");
  write(fake, df);
  const std::string rec2 = dir.path("none.sqlite");
  st = run_import(dir, {"--format", "ulog", fake, "--out", rec2}, &log);
  EXPECT_EQ(st.code, 1) << log;
  EXPECT_NE(log.find("fake.ulg: byte 0: not a ULog file"), std::string::npos) << log;
  EXPECT_FALSE(std::filesystem::exists(rec2));
  // The same output again: refused, the first recording intact.
  st = run_import(dir, {"--format", "ulog", ulg, "--out", rec}, &log);
  EXPECT_EQ(st.code, 1) << log;
  EXPECT_NE(log.find("exists"), std::string::npos) << log;
  SQLite::Database db(rec);
  recording::expand_streams(db);
  EXPECT_EQ(db.execAndGet("SELECT count(*) FROM imu").getInt(), 975);
}

// Two flights of 500 IMU samples at 250 Hz, each with a fault whose severity
// ramps in from 1.2 s, motor commands at every sample, and detections of an
// inference service (some warming up, some alarms), as the recorder writes
// them.
void make_recording(const std::string& path) {
  recording::RecordingWriter w(path, "test");
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  for (std::uint32_t id : {3u, 5u}) {
    rotorguard::FlightInfo f;
    f.vehicle_id(id);
    f.imu_rate(250.0);
    f.control_rate(250.0);
    f.duration(2.0);
    f.tag("round trip");
    w.add(f);
    // On the ground until 0.3 s; flight 5 lands at 1.9 s.
    for (const auto& [t, kind] : {std::pair{4'000'000ull, rotorguard::EVENT_SPAWNED}, {300'000'000ull, rotorguard::EVENT_TOOK_OFF},
                                  {1'900'000'000ull, rotorguard::EVENT_LANDED}}) {
      if (id == 3 && kind == rotorguard::EVENT_LANDED) continue;
      rotorguard::VehicleEvent e;
      e.vehicle_id(id);
      e.stamp_ns(t);
      e.kind(kind);
      if (kind == rotorguard::EVENT_SPAWNED) e.detail("landed");
      w.add(e);
    }
    rotorguard::FaultCommand fc;
    fc.vehicle_id(id);
    fc.condition(id == 3 ? rotorguard::CONDITION_STABILIZE : rotorguard::CONDITION_FAILURE);
    fc.rotor(static_cast<std::uint8_t>(id == 3 ? 2 : 4));
    fc.severity(id == 3 ? 0.3 : 1.0);
    fc.onset_ns(1'200'000'000);
    w.add(fc);
    rotorguard::RecordBatch b;
    for (std::uint64_t k = 0; k < 500; ++k) {
      const std::uint64_t t = 4'000'000 * (k + 1);
      rotorguard::ImuSample s;
      s.vehicle_id(id);
      s.seq(k);
      s.stamp_ns(t);
      s.gyro({0.1 * n(rng), 0.1 * n(rng), 0.1 * n(rng)});
      s.specific_force({n(rng), n(rng), -9.81 + n(rng)});
      b.imu().push_back(s);
      rotorguard::GroundTruth g;
      g.vehicle_id(id);
      g.seq(k);
      g.stamp_ns(t);
      const bool faulty = t >= 1'200'000'000;
      g.condition(faulty ? fc.condition() : rotorguard::CONDITION_HOVER);
      g.rotor(faulty ? fc.rotor() : 0);
      g.severity(faulty ? fc.severity() * std::min(1.0, double(t - 1'200'000'000) / 4e8) : 0.0);
      // Every rotor's own state: the fault's rotor loses what the severity
      // says; on flight 3 rotor 4 also runs at 0.9 (a second fault).
      g.rotor_conditions().fill(rotorguard::CONDITION_HOVER);
      g.rotor_effectiveness().fill(1.0);
      if (faulty) {
        g.rotor_conditions()[std::size_t(fc.rotor() - 1)] = fc.condition();
        g.rotor_effectiveness()[std::size_t(fc.rotor() - 1)] =
            fc.condition() == rotorguard::CONDITION_FAILURE ? 0.0 : 1.0 - g.severity();
        if (id == 3) g.rotor_conditions()[3] = rotorguard::CONDITION_ABRUPT, g.rotor_effectiveness()[3] = 0.9;
      }
      b.truth().push_back(g);
      rotorguard::MotorCommand m;
      m.vehicle_id(id);
      m.stamp_ns(t);
      m.command({0.5 + 0.01 * n(rng), 0.5, 0.5, 0.45});
      b.commands().push_back(m);
    }
    w.add(b);
    for (std::uint64_t k = 50; k < 500; k += 10) {
      rotorguard::Detection d;
      d.vehicle_id(id);
      d.seq(k);
      d.stamp_ns(4'000'000 * (k + 1));
      d.classes(21);
      for (auto& p : d.probabilities()) p = static_cast<float>(std::abs(n(rng)));
      const bool faulty = d.stamp_ns() >= 1'300'000'000;
      d.condition(faulty ? (id == 3 ? rotorguard::CONDITION_STABILIZE : rotorguard::CONDITION_FAILURE)
                         : rotorguard::CONDITION_HOVER);
      d.rotor(faulty ? (id == 3 ? 2 : 4) : 0);
      d.margin(static_cast<float>(std::abs(n(rng))));
      d.state(k < 100 ? rotorguard::DETECTION_WARMING_UP : faulty ? rotorguard::DETECTION_ALARM : rotorguard::DETECTION_NOMINAL);
      d.alarm_condition(d.state() == rotorguard::DETECTION_ALARM ? d.condition() : rotorguard::CONDITION_HOVER);
      d.alarm_rotor(d.state() == rotorguard::DETECTION_ALARM ? d.rotor() : 0);
      d.latency_ns(100'000 + k);
      w.add(d);
    }
    rotorguard::VehicleEvent e;
    e.vehicle_id(id);
    e.stamp_ns(2'000'000'000);
    e.kind(rotorguard::EVENT_FINISHED);
    w.add(e);
  }
  w.close();
}

// Every row of `query` (columns as text; REALs rounded to float32, as a ULog
// holds them).
std::vector<std::string> rows(const std::string& path, const std::string& query) {
  SQLite::Database db(path);
  recording::expand_streams(db);
  SQLite::Statement q(db, query);
  std::vector<std::string> out;
  while (q.executeStep()) {
    std::string r;
    for (int c = 0; c < q.getColumnCount(); ++c) {
      const SQLite::Column v = q.getColumn(c);
      if (v.isFloat()) {
        r += std::to_string(static_cast<float>(v.getDouble()));
      } else if (v.isBlob()) {
        r += std::string(static_cast<const char*>(v.getBlob()), std::size_t(v.getBytes()));
      } else {
        r += v.getString();
      }
      r += '|';
    }
    out.push_back(r);
  }
  return out;
}

// Export to ULog and import again: the same IMU samples, ground truth (the
// ramp of severity included), motor commands and detections, within float32;
// the flight's label from the truth.
TEST(ImportBinary, AUlogExportedAndImportedAgainGivesTheSameFlight) {
  TempDir dir;
  const std::string rec = dir.path("orig.sqlite"), out = dir.path("ulogs");
  make_recording(rec);
  std::string log;
  ExitStatus st = rotorguard::testing::run_tool(dir, "rotorguard-export", {"--in", rec, "--format", "ulog", "--out", out}, &log);
  ASSERT_EQ(st.code, 0) << log;
  const std::string a = out + "/flight-3.ulg", b = out + "/flight-5.ulg";
  ASSERT_TRUE(std::filesystem::exists(a) && std::filesystem::exists(b)) << log;
  // It is a ULog PX4's tools read: header, the four topics, the info.
  const logs::Ulog u = logs::read_ulog(a);
  EXPECT_TRUE(u.problems.empty());
  EXPECT_EQ(u.info.at("sys_name"), "rotorguard");
  EXPECT_EQ(u.info.at("rotorguard_label"), "rotor 2 stabilize");
  EXPECT_EQ(u.parameter("IMU_INTEG_RATE").value_or(0), 250);
  ASSERT_NE(u.topic("sensor_combined"), nullptr);
  EXPECT_EQ(u.topic("sensor_combined")->count(), 500u);
  EXPECT_EQ(u.topic("actuator_motors")->count(), 500u);
  EXPECT_EQ(u.topic("rotorguard_truth")->count(), 500u);
  EXPECT_EQ(u.topic("rotorguard_detection")->count(), 45u);
  EXPECT_EQ(u.start_us, 4000u);
  const std::string back = dir.path("back.sqlite");
  st = run_import(dir, {"--format", "ulog", a, b, "--out", back}, &log);
  ASSERT_EQ(st.code, 0) << log;
  // The flights are numbered 1 and 2 in the import: compare by order.
  const auto same = [&](const std::string& what, const std::string& columns, const std::string& table,
                        const std::string& order) {
    for (const auto& [from, to] : {std::pair{3, 1}, std::pair{5, 2}}) {
      const auto x = rows(rec, "SELECT " + columns + " FROM " + table + " WHERE flight = " + std::to_string(from) + " ORDER BY " + order);
      const auto y = rows(back, "SELECT " + columns + " FROM " + table + " WHERE flight = " + std::to_string(to) + " ORDER BY " + order);
      EXPECT_FALSE(x.empty()) << what;
      EXPECT_EQ(x, y) << what << " of flight " << from;
    }
  };
  same("IMU", "seq, stamp_ns, gyro_x, gyro_y, gyro_z, accel_x, accel_y, accel_z", "imu", "seq");
  same("ground truth", "seq, stamp_ns, condition, rotor, severity", "ground_truth", "seq");
  same("motor commands", "stamp_ns, u1, u2, u3, u4", "motor_command", "stamp_ns");
  same("each rotor's truth", "seq, condition_1, condition_2, condition_3, condition_4, effectiveness_1, effectiveness_2, "
       "effectiveness_3, effectiveness_4", "ground_truth", "seq");
  // Samples k = 299 .. 499 (stamps 4 ms x (k + 1) from 1.2 s on) of flight 3.
  EXPECT_EQ(rows(back, "SELECT count(*) FROM ground_truth WHERE flight = 1 AND condition_4 = 'abrupt' AND "
                       "effectiveness_4 > 0.89 AND effectiveness_4 < 0.91"),
            (std::vector<std::string>{"201|"}));
  same("detections", "seq, stamp_ns, label, margin, state, alarm, latency_ns, probabilities", "detections", "stamp_ns");
  // The flight phase, through PX4's vehicle_land_detected.
  EXPECT_EQ(u.topic("vehicle_land_detected")->count(), 2u);
  const dataset::Recording ra = dataset::load_flights(rec), rb = dataset::load_flights(back);
  ASSERT_EQ(ra.flights.size(), 2u);
  ASSERT_EQ(rb.flights.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(ra.flights[std::size_t(k)].phases.size(), k == 0 ? 2u : 3u);
    EXPECT_EQ(ra.flights[std::size_t(k)].phases, rb.flights[std::size_t(k)].phases) << "flight " << k;
  }
  EXPECT_EQ(rows(back, "SELECT label FROM flights ORDER BY flight"),
            (std::vector<std::string>{"rotor 2 stabilize|", "rotor 4 failure|"}));
  // One flight: the file itself; ULog with decimation: refused.
  st = rotorguard::testing::run_tool(dir, "rotorguard-export", {"--in", rec, "--format", "ulog", "--flights", "5", "--out", dir.path("one.ulg")}, &log);
  EXPECT_EQ(st.code, 0) << log;
  EXPECT_EQ(logs::read_ulog(dir.path("one.ulg")).topic("sensor_combined")->count(), 500u);
  st = rotorguard::testing::run_tool(dir, "rotorguard-export", {"--in", rec, "--format", "ulog", "--rate", "50", "--out", dir.path("x.ulg")}, &log);
  EXPECT_EQ(st.code, 1) << log;
  EXPECT_FALSE(std::filesystem::exists(dir.path("x.ulg")));
}

// The public logs (../shared/data/README.md): every one imports, at its
// logged rate, with its parameters.
TEST(Import, RealPx4AndArdupilotLogs) {
  const std::filesystem::path data = std::filesystem::path("..") / "shared" / "data";
  if (!std::filesystem::is_directory(data)) GTEST_SKIP() << data << " is absent: real logs not imported";
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(data / "px4-rflymad")) {
    if (e.path().extension() != ".ulg") continue;
    const ImportedLog log = from_ulog(e.path().string());
    EXPECT_GT(log.median_rate_hz, 240.0) << e.path();
    EXPECT_LT(log.median_rate_hz, 260.0) << e.path();
    EXPECT_TRUE(log.meta.count("param_IMU_GYRO_CUTOFF")) << e.path();
    EXPECT_FALSE(log.commands.empty()) << e.path();
    // The flight its land detector says: on the ground, airborne for 19-23 s
    // (climb, hover, the failure and the fall), on the ground again.
    std::vector<std::pair<std::string, double>> phase;
    for (const EventRow& ev : log.events)
      if (ev.kind == "spawned" || ev.kind == "took_off" || ev.kind == "landed") phase.emplace_back(ev.kind, 1e-9 * double(ev.stamp_ns));
    ASSERT_EQ(phase.size(), 3u) << e.path();
    EXPECT_EQ(phase[0].first + phase[1].first + phase[2].first, "spawnedtook_offlanded") << e.path();
    EXPECT_GT(phase[2].second - phase[1].second, 19.0) << e.path();
    EXPECT_LT(phase[2].second - phase[1].second, 23.0) << e.path();
    EXPECT_TRUE(std::any_of(log.events.begin(), log.events.end(), [](const EventRow& ev) { return ev.kind == "armed"; }))
        << e.path();
    ++n;
  }
  for (const auto& e : std::filesystem::directory_iterator(data / "ardupilot-rrc")) {
    if (e.path().extension() != ".bin") continue;
    const ImportedLog log = from_dataflash(e.path().string(), 0);
    EXPECT_NEAR(log.median_rate_hz, 25.0, 0.5) << e.path();
    EXPECT_EQ(log.meta.at("param_INS_GYRO_FILTER"), "20") << e.path();
    EXPECT_EQ(log.meta.at("firmware").rfind("ArduCopter V4.", 0), 0u) << e.path();
    EXPECT_TRUE(std::any_of(log.events.begin(), log.events.end(), [](const EventRow& ev) { return ev.kind == "took_off"; }))
        << e.path() << ": EV NOT_LANDED";
    ++n;
  }
  EXPECT_EQ(n, 8);
}

}  // namespace
}  // namespace rotorguard::import
