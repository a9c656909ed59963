// Export speed on a recording the size of the paper preset (3 million IMU rows).
// Skipped unless ROTORGUARD_EXPORT_BENCH_ROWS is set (e.g. 3000000): building the
// recording takes a while. ROTORGUARD_EXPORT_BENCH_FILE keeps the recording there
// (and reuses it when it exists) for timing the binary by hand.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "export/exporter.hpp"
#include "process.hpp"
#include "recording/recording.hpp"

namespace rotorguard::exporter::testing {
namespace {

// `rows` IMU samples over 20 flights at 500 Hz, states and commands at 250 Hz.
void make_big_recording(const std::string& path, std::uint64_t rows) {
  constexpr std::uint32_t kFlights = 20;
  const std::uint64_t steps = rows / kFlights / 2;
  recording::RecordingWriter w(path, "export speed test");
  for (std::uint32_t v = 1; v <= kFlights; ++v) {
    rotorguard::FlightInfo f;
    f.vehicle_id(v);
    f.payload(0.1 * v);
    f.wind_speed(v % 5);
    w.add(f);
  }
  for (std::uint64_t k = 0; k <= steps; ++k) {
    rotorguard::RecordBatch b;
    for (std::uint32_t v = 1; v <= kFlights; ++v) {
      for (std::uint64_t j = 0; k > 0 && j < 2; ++j) {
        rotorguard::ImuSample s;
        s.vehicle_id(v);
        s.seq(2 * k - 2 + j);
        s.stamp_ns((4 * k - 2 + 2 * j) * 1000000);
        const double x = 1e-3 * static_cast<double>(s.seq());
        s.gyro({std::sin(x), std::cos(x), 0.01 * x});
        s.specific_force({0.1 * std::sin(x), 0.2 * std::cos(x), -9.81 + 0.01 * std::sin(3 * x)});
        b.imu().push_back(s);
        rotorguard::GroundTruth t;
        t.vehicle_id(v);
        t.seq(s.seq());
        t.stamp_ns(s.stamp_ns());
        if (k > steps / 2) {
          t.condition(rotorguard::CONDITION_ABRUPT);
          t.rotor(1 + v % 4);
          t.severity(0.4);
        }
        b.truth().push_back(t);
      }
      rotorguard::VehicleState st;
      st.vehicle_id(v);
      st.stamp_ns(4 * k * 1000000);
      const double y = 1e-4 * static_cast<double>(k);
      st.position({std::sin(y), std::cos(y), -5 - std::sin(y)});
      st.velocity({std::cos(y), -std::sin(y), 0.1});
      st.attitude({std::cos(y), 0.01, 0.02, std::sin(y)});
      st.battery_voltage(12.6 - y);
      st.battery_current(10 + y);
      b.states().push_back(st);
      rotorguard::MotorCommand c;
      c.vehicle_id(v);
      c.stamp_ns(st.stamp_ns());
      c.command({0.5, 0.5, 0.5, 0.5});
      b.commands().push_back(c);
    }
    w.add(b);
    if (k % 250 == 0) w.commit();
  }
  w.close();
}

TEST(ExportSpeed, PaperPreset) {
  const char* rows_env = std::getenv("ROTORGUARD_EXPORT_BENCH_ROWS");
  if (!rows_env) GTEST_SKIP() << "set ROTORGUARD_EXPORT_BENCH_ROWS (e.g. 3000000) to measure";
  rotorguard::testing::TempDir dir;
  const char* file_env = std::getenv("ROTORGUARD_EXPORT_BENCH_FILE");
  const std::string rec = file_env ? file_env : dir.path("big.sqlite");
  if (!std::filesystem::exists(rec)) {
    const auto t0 = std::chrono::steady_clock::now();
    make_big_recording(rec, std::stoull(rows_env));
    std::cout << "built " << rec << " in "
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s\n";
  }
  for (Format f : {Format::kCsv, Format::kArff}) {
    for (Schema s : {Schema::kPaper, Schema::kFull}) {
      Options o;
      o.in = rec;
      o.out = dir.path("big.out");
      o.format = f;
      o.schema = s;
      const Stats st = export_recording(o);
      std::cout << (f == Format::kCsv ? "csv " : "arff ") << schema_name(s) << ": " << st.rows << " rows in "
                << st.seconds << " s = " << static_cast<double>(st.rows) / st.seconds << " rows/s, "
                << std::filesystem::file_size(o.out) / 1e6 << " MB\n";
      EXPECT_GT(st.rows, 0u);
    }
  }
}

}  // namespace
}  // namespace rotorguard::exporter::testing
