// rotorguard-replay SRC: a recording's or a flight log's IMU published again
// on DDS, in real time (or --speed times it) or as fast as its readers take
// it, so that rotorguard-inference, the monitor and any DDS tool run on a
// real flight.
//  - SRC: a rotorguard recording (.sqlite), or a log rotorguard-import reads
//    (.ulg PX4 ULog, .bin ArduPilot DataFlash, .csv with --columns), through
//    the importer's readers; a log's flights are numbered 1.. as imported.
//  - --as rotorguard: rotorguard/imu (ImuSample, keyed by the flight's id as
//    vehicle id, stamps as recorded), reliable: --fast blocks on the slowest
//    reader, nothing is lost. --as px4: PX4's uXRCE-DDS topic
//    rt/fmu/out/sensor_combined (rt/uav_<id>/fmu/out/... for several flights),
//    px4_msgs::msg::dds_::SensorCombined_, best effort as PX4's client writes
//    it, timestamps in us (a ULog's as logged, a recording's stamp_ns / 1000).
//  - The flight phase beside the IMU (the arm gate of rotorguard-inference
//    reads it): a recording's spawned/took_off/landed/crashed events, a log's
//    land detector (rotorguard-import's events), as rotorguard/vehicle_event
//    (--as rotorguard) or PX4's rt/[uav_<id>/]fmu/out/vehicle_land_detected
//    (--as px4: on each change and once a second, as PX4 publishes it).
//  - Time: every flight starts at once (each from its first sample); sample
//    k of a flight is published at its stamp minus the flight's first,
//    divided by --speed.
// Rather than a service of its own shape, a tool: it reads, publishes, waits
// for its readers' acknowledgements, and exits.
#include <spdlog/spdlog.h>

#include <SQLiteCpp/SQLiteCpp.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "dds/participant.hpp"
#include "dataset/dataset.hpp"
#include "labels/holds.hpp"
#include "dds/types.hpp"
#include "import/import.hpp"
#include "inference/foreign_dds.hpp"
#include "recording/recording.hpp"
#include "util/app.hpp"
#include "config/print_schema.hpp"

namespace {

namespace im = rotorguard::import;
namespace util = rotorguard::util;
namespace rd = rotorguard::dds;

struct Flight {
  std::uint32_t id = 0;
  std::vector<im::ImuRow> imu;
  std::vector<std::pair<std::uint64_t, bool>> phases;  // (stamp_ns, airborne), in time order
};

// A log's flight phase from its imported events (as dataset::Flight::phases).
std::vector<std::pair<std::uint64_t, bool>> phases_of(const std::vector<im::EventRow>& events) {
  std::vector<std::pair<std::uint64_t, bool>> out;
  for (const im::EventRow& e : events)
    if (const auto airborne = rotorguard::labels::phase_of_event(e.kind, e.detail)) out.emplace_back(e.stamp_ns, *airborne);
  return out;
}

std::vector<Flight> from_recording(const std::string& path, const std::vector<std::uint32_t>& only) {
  std::unique_ptr<SQLite::Database> db = rotorguard::recording::open_recording(path);
  std::vector<Flight> out;
  try {
    rotorguard::recording::scan_imu_only(*db, [&](std::uint32_t id, const std::vector<rotorguard::recording::ImuRow>& rows) {
      if (!only.empty() && std::find(only.begin(), only.end(), id) == only.end()) return;
      out.push_back({id, {}, {}});
      out.back().imu.reserve(rows.size());
      for (const rotorguard::recording::ImuRow& s : rows) {
        im::ImuRow r;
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
  for (const rotorguard::dataset::Flight& f : rotorguard::dataset::load_flights(path).flights) {
    for (Flight& o : out)
      if (o.id == f.id) o.phases = f.phases;
  }
  return out;
}

// One sample to publish: flight index, sample index (or phase report index),
// when (relative) [ns].
struct Due {
  std::uint64_t at_ns;
  std::size_t flight, sample;
  bool phase = false;  // a flight-phase report: fl[flight].phases[sample]
};

constexpr std::uint64_t kLandDetectedPeriodNs = 1'000'000'000;  // PX4 repeats its land state about once a second

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rotorguard-replay: publishes a recording's or a flight log's IMU on DDS again, in real time (or "
               "--speed times it) or as fast as its readers take it (--fast), on rotorguard/imu or PX4's "
               "sensor_combined topic, so that rotorguard-inference, rotorguard-monitor and any DDS tool run on a "
               "real flight. It waits for its readers, publishes, waits for their acknowledgements and exits.",
               "rotorguard-replay"};
  util::CommonOptions common;
  util::add_common_options(app, common);
  std::string src, format = "auto", as = "rotorguard", columns;
  std::vector<std::uint32_t> flights;
  double speed = 1.0, wait_s = 30.0;
  bool fast = false;
  int readers = 1, instance = 0;
  app.add_option("source", src, "Recording (.sqlite) or flight log (.ulg, .bin, .csv)")->required()->check(CLI::ExistingFile);
  app.add_option("--format", format, "auto (by the file's extension), recording, ulog, dataflash or csv")
      ->check(CLI::IsMember({"auto", "recording", "ulog", "dataflash", "csv"}))
      ->capture_default_str();
  app.add_option("--columns", columns, "A CSV's column map, as rotorguard-import --columns");
  app.add_option("--imu-instance", instance, "A DataFlash log's IMU instance")->check(CLI::Range(0, 7))->capture_default_str();
  app.add_option("--flights", flights, "Only these flights (a recording's ids), e.g. --flights 1,3")->delimiter(',');
  app.add_option("--as", as, "rotorguard (rotorguard/imu, reliable) or px4 (rt/[uav_<id>/]fmu/out/sensor_combined, best effort)")
      ->check(CLI::IsMember({"rotorguard", "px4"}))
      ->capture_default_str();
  auto* speed_opt = app.add_option("--speed", speed, "Times real time")->check(CLI::Range(0.01, 1000.0))->capture_default_str();
  app.add_flag("--fast", fast, "As fast as the readers take it (reliable rotorguard/imu only)")->excludes(speed_opt);
  app.add_option("--wait-readers", readers, "Readers to wait for before publishing (0: none)")
      ->check(CLI::Range(0, 1000))->capture_default_str();
  app.add_option("--wait-timeout", wait_s, "Longest wait for them [s]")->check(CLI::Range(0.0, 3600.0))->capture_default_str();
  rd::ParticipantOptions po;
  po.name = "rotorguard-replay";
  rd::add_dds_options(app, po);
  rotorguard::config::add_print_schema(app, "rotorguard-replay", {});
  return util::run_main(app, argc, argv, [&]() -> int {
    util::init_logging("replay", common.log_level);
    auto& stop = util::install_stop_signals();
    if (fast && as == "px4") {
      throw std::runtime_error("--fast needs a reliable topic: PX4's sensor_combined is best effort and would lose "
                               "what a reader cannot take; use --speed");
    }
    std::string kind = format;
    if (kind == "auto") {
      const std::string ext = std::filesystem::path(src).extension().string();
      kind = ext == ".sqlite" || ext == ".db" ? "recording" : ext == ".ulg" ? "ulog" : ext == ".bin" ? "dataflash"
             : ext == ".csv"                  ? "csv"
                                              : "";
      if (kind.empty()) throw std::runtime_error(src + ": cannot tell its format from '" + ext + "': give --format");
    }
    std::vector<Flight> fl;
    if (kind == "recording") {
      fl = from_recording(src, flights);
    } else {
      im::ImportedLog log = kind == "ulog" ? im::from_ulog(src) : kind == "dataflash" ? im::from_dataflash(src, instance)
                                                                                      : im::from_csv(src, im::parse_csv_map(columns));
      fl.push_back({1, std::move(log.imu), phases_of(log.events)});
    }
    if (fl.empty() || fl.front().imu.empty()) throw std::runtime_error(src + ": no IMU samples to replay");
    std::vector<Due> due;
    for (std::size_t f = 0; f < fl.size(); ++f) {
      const std::uint64_t first = fl[f].imu.front().stamp_ns, last = fl[f].imu.back().stamp_ns;
      for (std::size_t k = 0; k < fl[f].imu.size(); ++k) due.push_back({fl[f].imu[k].stamp_ns - first, f, k});
      // Each phase report at its time (one before the first sample at the
      // start); as PX4 the state so far again every second.
      const auto& ph = fl[f].phases;
      for (std::size_t k = 0; k < ph.size(); ++k) {
        if (ph[k].first > last) break;
        const std::uint64_t at = ph[k].first > first ? ph[k].first - first : 0;
        due.push_back({at, f, k, true});
        if (as != "px4") continue;
        const std::uint64_t until = k + 1 < ph.size() ? std::min(ph[k + 1].first, last) : last;
        for (std::uint64_t t = std::max(ph[k].first, first) + kLandDetectedPeriodNs; t < until; t += kLandDetectedPeriodNs)
          due.push_back({t - first, f, k, true});
      }
    }
    std::stable_sort(due.begin(), due.end(), [](const Due& a, const Due& b) { return a.at_ns < b.at_ns; });

    rd::resolve_domain(po);
    rd::Participant participant(po);
    const bool px4 = as == "px4";
    std::vector<rd::Writer<px4_msgs::msg::dds_::SensorCombined_>> px4_writers;
    std::vector<rd::Writer<px4_msgs::msg::dds_::VehicleLandDetected_>> land_writers;
    rd::Writer<rotorguard::ImuSample> imu_writer;
    rd::Writer<rotorguard::VehicleEvent> event_writer;
    std::size_t phase_reports = 0;
    for (const Flight& f : fl) phase_reports += f.phases.size();
    std::vector<std::string> topics;
    if (px4) {
      for (const Flight& f : fl) {
        topics.push_back(fl.size() == 1 ? "rt/fmu/out/sensor_combined"
                                        : "rt/uav_" + std::to_string(f.id) + "/fmu/out/sensor_combined");
        px4_writers.push_back(participant.writer_absolute<px4_msgs::msg::dds_::SensorCombined_>(topics.back(), rd::profile::kReplayPx4Writer));
        if (!f.phases.empty()) {
          const std::string land = fl.size() == 1 ? "rt/fmu/out/vehicle_land_detected"
                                                  : "rt/uav_" + std::to_string(f.id) + "/fmu/out/vehicle_land_detected";
          land_writers.push_back(participant.writer_absolute<px4_msgs::msg::dds_::VehicleLandDetected_>(land, rd::profile::kReplayPx4Writer));
        } else {
          land_writers.emplace_back();
        }
      }
    } else {
      imu_writer = participant.writer<rotorguard::ImuSample>(rd::stream::kImu, rd::profile::kStreamWriter);
      topics.push_back(participant.topic_name(rd::stream::kImu));
      if (phase_reports > 0) event_writer = participant.writer<rotorguard::VehicleEvent>(rd::stream::kVehicleEvent, rd::profile::kLatchedWriter);
    }
    const auto matched = [&] {
      int least = px4 ? 1 << 30 : imu_writer.matched();
      for (auto& w : px4_writers) least = std::min(least, w.matched());
      return least;
    };
    std::string names;
    for (const auto& t : topics) names += (names.empty() ? "" : ", ") + t;
    if (readers > 0) {
      spdlog::info("waiting up to {:.0f} s for {} reader(s) of {}", wait_s, readers, names);
      if (!rd::wait_until([&] { return matched() >= readers || stop.load(); },
                           std::chrono::milliseconds(static_cast<long long>(wait_s * 1000)))) {
        spdlog::error("no {} reader(s) of {} within {:.0f} s", readers, names, wait_s);
        return 1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the readers' side of the match
    }
    std::size_t total = 0;
    for (const Flight& f : fl) total += f.imu.size();
    spdlog::info("replaying {} IMU samples of {} flight(s) from {} on {} {}", total, fl.size(), src, names,
                 fast ? "as fast as the readers take them" : fmt::format("at {}x real time", speed));
    spdlog::info(phase_reports > 0 ? "and their flight phase ({} report(s)) on {}" : "no flight phase in the source{}{}",
                 phase_reports > 0 ? std::to_string(phase_reports) : "",
                 phase_reports > 0 ? (px4 ? "[rt/uav_<id>]/fmu/out/vehicle_land_detected" : participant.topic_name(rd::stream::kVehicleEvent))
                                   : "");
    const auto t0 = std::chrono::steady_clock::now();
    std::uint64_t written = 0, refused = 0;
    for (const Due& d : due) {
      if (stop.load()) break;
      if (!fast) {
        std::this_thread::sleep_until(t0 + std::chrono::nanoseconds(static_cast<long long>(double(d.at_ns) / speed)));
      }
      if (d.phase) {
        const auto& [stamp_ns, airborne] = fl[d.flight].phases[d.sample];
        if (px4) {
          px4_msgs::msg::dds_::VehicleLandDetected_ m;
          m.timestamp(std::max(stamp_ns, fl[d.flight].imu.front().stamp_ns + d.at_ns) / 1000);
          m.landed(!airborne);
          m.maybe_landed(!airborne);
          m.ground_contact(!airborne);
          land_writers[d.flight].write(m);
        } else {
          rotorguard::VehicleEvent e;
          e.vehicle_id(fl[d.flight].id);
          e.stamp_ns(stamp_ns);
          e.kind(airborne ? rotorguard::EVENT_TOOK_OFF : rotorguard::EVENT_LANDED);
          event_writer.write(e);
        }
        continue;
      }
      const im::ImuRow& r = fl[d.flight].imu[d.sample];
      bool ok = false;
      if (px4) {
        px4_msgs::msg::dds_::SensorCombined_ s;
        s.timestamp(r.stamp_ns / 1000);
        s.gyro_rad({float(r.gyro[0]), float(r.gyro[1]), float(r.gyro[2])});
        s.accelerometer_m_s2({float(r.force[0]), float(r.force[1]), float(r.force[2])});
        const std::uint64_t prev = d.sample > 0 ? fl[d.flight].imu[d.sample - 1].stamp_ns : r.stamp_ns;
        s.gyro_integral_dt(static_cast<std::uint32_t>((r.stamp_ns - prev) / 1000));
        s.accelerometer_integral_dt(s.gyro_integral_dt());
        ok = px4_writers[d.flight].write(s);
      } else {
        rotorguard::ImuSample s;
        s.vehicle_id(fl[d.flight].id);
        s.stamp_ns(r.stamp_ns);
        s.seq(d.sample);
        s.gyro({r.gyro[0], r.gyro[1], r.gyro[2]});
        s.specific_force({r.force[0], r.force[1], r.force[2]});
        ok = imu_writer.write(s);
      }
      ok ? ++written : ++refused;
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!px4) imu_writer.wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10, 0));
    if (event_writer) event_writer.wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
    spdlog::info("replayed {} of {} samples in {:.2f} s ({:.0f} samples/s){}", written, total, wall,
                 wall > 0 ? double(written) / wall : 0.0,
                 refused ? fmt::format("; DDS refused {}", refused) : std::string());
    return stop.load() ? 130 : 0;
  });
}
