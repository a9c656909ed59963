// What a recording costs on disk and how fast the trainer reads it: per
// file, its bytes per flight-second (and so per 60 s flight at its IMU rate)
// and dataset::load's rate in IMU samples per second (the trainer's and the
// evaluator's loader; best of --repeat runs, the file in the page cache after
// the first). rotorguard-campaign --convert writes one encoding from the other.
//
//   rotorguard-bench-recording REC.sqlite... [--repeat N] [--motor-commands] [--vibration-products]
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "dataset/dataset.hpp"
#include "recording/recording.hpp"
#include "recording/streams.hpp"
#include "config/print_schema.hpp"
#include "recording/catalog.hpp"

namespace rec = rotorguard::recording;
namespace ds = rotorguard::dataset;

int main(int argc, char** argv) {
  CLI::App app{"rotorguard-bench-recording: bytes per flight-second of recordings and the trainer's load rate",
               "rotorguard-bench-recording"};
  std::vector<std::string> files;
  int repeat = 3;
  ds::WindowSpec spec;
  app.add_option("recordings", files, "Recordings (.sqlite), either encoding")->required()->check(CLI::ExistingFile);
  app.add_option("--repeat", repeat, "Loads per file; the best counts")->check(CLI::Range(1, 100))->capture_default_str();
  app.add_flag("--motor-commands", spec.motor_commands, "Load u1..u4 as channels too (the trainer's --motor-commands)");
  app.add_flag("--vibration-products", spec.vibration_products, "Add the vibration products (as the trainer does)");
  rotorguard::config::add_print_schema(app, "rotorguard-bench-recording", {});
  CLI11_PARSE(app, argc, argv);
  try {
    std::printf("%-40s %-8s %7s %10s %9s %12s %14s %12s\n", "recording", "encoding", "flights", "IMU", "flight-h",
                "B/flight-s", "MB/60s flight", "load M/s");
    for (const std::string& path : files) {
      auto db = rec::open_recording(path);
      const rec::Encoding encoding = rec::encoding_of(*db);
      // Flight-seconds: each flight's IMU samples over its IMU rate.
      double flight_s = 0;
      std::size_t flights = 0;
      {
        for (const rec::FlightRow& f : rec::flight_rows(*db)) {
          if (!(f.imu_rate_hz.value_or(0.0) > 0)) continue;
          const auto id = f.flight;
          const double rate = *f.imu_rate_hz;
          const std::uint64_t n = rec::count_samples(*db, rec::Stream::kImu, id);
          if (n == 0) continue;
          flight_s += static_cast<double>(n) / rate;
          ++flights;
        }
      }
      const std::uint64_t imu = rec::count_samples(*db, rec::Stream::kImu);
      db.reset();
      const double bytes = static_cast<double>(std::filesystem::file_size(path));
      double best = 1e30;
      std::size_t loaded = 0;
      for (int i = 0; i < repeat; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        const ds::Recording r = ds::load(path, spec);
        best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        loaded = 0;
        for (const ds::Flight& f : r.flights) loaded += f.truth.size();
      }
      const double per_s = flight_s > 0 ? bytes / flight_s : 0;
      std::printf("%-40s %-8s %7zu %10llu %9.2f %12.0f %14.3f %12.2f\n", path.c_str(), rec::encoding_name(encoding),
                  flights, static_cast<unsigned long long>(imu), flight_s / 3600, per_s, per_s * 60 / 1e6,
                  static_cast<double>(loaded) / best / 1e6);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rotorguard-bench-recording: %s\n", e.what());
    return 1;
  }
  return 0;
}
