#include <SQLiteCpp/SQLiteCpp.h>

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "dataset/dataset.hpp"
#include "labels/holds.hpp"
#include "recording/recording.hpp"
#include "replay/replay.hpp"

namespace rotorguard::replay {
namespace {

// A log's flight phase from its imported events (as dataset::Flight::phases).
std::vector<std::pair<std::uint64_t, bool>> phases_of(const std::vector<import::EventRow>& events) {
  std::vector<std::pair<std::uint64_t, bool>> out;
  for (const import::EventRow& e : events)
    if (const auto airborne = labels::phase_of_event(e.kind, e.detail)) out.emplace_back(e.stamp_ns, *airborne);
  return out;
}

std::vector<Flight> from_recording(const std::string& path, const std::vector<std::uint32_t>& only) {
  std::unique_ptr<SQLite::Database> db = recording::open_recording(path);
  std::vector<Flight> out;
  try {
    recording::scan_imu_only(*db, [&](std::uint32_t id, const std::vector<recording::ImuRow>& rows) {
      if (!only.empty() && std::find(only.begin(), only.end(), id) == only.end()) return;
      out.push_back({id, {}, {}});
      out.back().imu.reserve(rows.size());
      for (const recording::ImuRow& s : rows) {
        import::ImuRow r;
        r.stamp_ns = s.stamp_ns;
        for (std::size_t k = 0; k < 3; ++k) {
          r.gyro[k] = s.v[k];
          r.force[k] = s.v[3 + k];
        }
        out.back().imu.push_back(r);
      }
    });
  } catch (const SQLite::Exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  for (const dataset::Flight& f : dataset::load_flights(path).flights) {
    for (Flight& o : out)
      if (o.id == f.id) o.phases = f.phases;
  }
  return out;
}

}  // namespace

std::vector<Flight> load_flights(const ReplayRequest& r) {
  std::string kind = r.format;
  if (kind == "auto") {
    const std::string ext = std::filesystem::path(r.src).extension().string();
    kind = ext == ".sqlite" || ext == ".db" ? "recording" : ext == ".ulg" ? "ulog" : ext == ".bin" ? "dataflash"
           : ext == ".csv"                  ? "csv"
                                            : "";
    if (kind.empty()) throw std::runtime_error(r.src + ": cannot tell its format from '" + ext + "': give --format");
  }
  std::vector<Flight> fl;
  if (kind == "recording") {
    fl = from_recording(r.src, r.flights);
  } else {
    import::ImportedLog log = kind == "ulog" ? import::from_ulog(r.src) : kind == "dataflash" ? import::from_dataflash(r.src, r.instance)
                                                                                    : import::from_csv(r.src, import::parse_csv_map(r.columns));
    fl.push_back({1, std::move(log.imu), phases_of(log.events)});
  }
  if (fl.empty() || fl.front().imu.empty()) throw std::runtime_error(r.src + ": no IMU samples to replay");
  return fl;
}

}  // namespace rotorguard::replay
