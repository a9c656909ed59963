#include "export/ulog_export.hpp"

#include <SQLiteCpp/SQLiteCpp.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <stdexcept>

#include "labels/holds.hpp"
#include "labels/labels.hpp"
#include "dynamics/rotor_fault.hpp"
#include "logs/ulog_writer.hpp"
#include "recording/catalog.hpp"
#include "recording/queries.hpp"
#include "recording/recording.hpp"

namespace rotorguard::exporter {
namespace {

using logs::UlogWriter;
using Bytes = std::vector<std::uint8_t>;

constexpr const char* kSensorCombined =
    "sensor_combined:uint64_t timestamp;float[3] gyro_rad;uint32_t gyro_integral_dt;"
    "int32_t accelerometer_timestamp_relative;float[3] accelerometer_m_s2;uint32_t accelerometer_integral_dt;"
    "uint8_t accelerometer_clipping;uint8_t gyro_clipping;uint8_t accel_calibration_count;"
    "uint8_t gyro_calibration_count;";
constexpr const char* kActuatorMotors =
    "actuator_motors:uint64_t timestamp;uint64_t timestamp_sample;uint16_t reversible_flags;float[12] control;";
constexpr const char* kTruth =
    "rotorguard_truth:uint64_t timestamp;uint64_t seq;uint8_t condition;uint8_t rotor;float severity;"
    "uint8_t[4] rotor_conditions;float[4] rotor_effectiveness;";
constexpr const char* kDetection =
    "rotorguard_detection:uint64_t timestamp;uint64_t seq;uint8_t condition;uint8_t rotor;uint8_t state;"
    "uint8_t alarm_condition;uint8_t alarm_rotor;uint8_t classes;float margin;uint64_t latency_ns;"
    "float[21] probabilities;";

// PX4's land detector, its first four flags (the place they have in every
// release): the flight phase, which rotorguard-import reads back.
constexpr const char* kLandDetected =
    "vehicle_land_detected:uint64_t timestamp;bool freefall;bool ground_contact;bool maybe_landed;bool landed;";

// A label's name ("rotor 2 failure", "hover") as (condition, rotor); hover for
// a name that is none of the 21.
std::pair<std::uint8_t, std::uint8_t> label_parts(const std::string& name) {
  const auto& names = labels::label_names();
  for (std::size_t l = 0; l < names.size(); ++l) {
    if (names[l] == name) {
      return {static_cast<std::uint8_t>(labels::condition_of(int(l))), static_cast<std::uint8_t>(labels::rotor_of(int(l)))};
    }
  }
  return {0, 0};
}

struct Event {  // one data message, in time order
  std::uint64_t t_us;
  int order;  // ties: IMU, truth, commands, detections
  std::uint16_t id;
  Bytes payload;
};

void write_flight(SQLite::Database& db, const std::string& in, std::uint32_t flight, const std::string& path,
                  UlogExportStats& stats) {
  const recording::queries::FlightHeader header = recording::queries::flight_header(db, flight);
  const double rate = header.imu_rate_hz;
  const std::string& label = header.label;
  const std::string& tag = header.tag;
  std::vector<Event> events;
  std::uint64_t previous_us = 0;
  bool first = true;
  recording::scan_imu(
      db,
      [&](std::uint32_t, const std::vector<recording::ImuRow>& imu,
          const std::vector<const recording::TruthRow*>& truth) {
        for (std::size_t i = 0; i < imu.size(); ++i) {
          const recording::ImuRow& r = imu[i];
          const std::uint64_t t_us = r.stamp_ns / 1000;
          const auto dt = static_cast<std::uint32_t>(first ? 0 : t_us - previous_us);
          Bytes p;
          UlogWriter::put(p, t_us);
          for (std::size_t k = 0; k < 3; ++k) UlogWriter::put(p, static_cast<float>(r.v[k]));
          UlogWriter::put(p, dt);
          UlogWriter::put(p, std::int32_t{0});
          for (std::size_t k = 0; k < 3; ++k) UlogWriter::put(p, static_cast<float>(r.v[3 + k]));
          UlogWriter::put(p, dt);
          p.insert(p.end(), {0, 0, 0, 0});
          events.push_back({t_us, 0, 0, std::move(p)});
          if (truth[i]) {
            const recording::TruthRow& t = *truth[i];
            Bytes g;
            UlogWriter::put(g, t_us);
            UlogWriter::put(g, r.seq);
            g.push_back(static_cast<std::uint8_t>(t.condition >= 0 ? t.condition : 0));
            g.push_back(static_cast<std::uint8_t>(t.rotor));
            UlogWriter::put(g, static_cast<float>(t.severity));
            for (int c : t.conditions) g.push_back(static_cast<std::uint8_t>(c >= 0 ? c : 0));
            for (double e : t.effectiveness) UlogWriter::put(g, static_cast<float>(e));
            events.push_back({t_us, 1, 2, std::move(g)});
          }
          previous_us = t_us;
          first = false;
          ++stats.imu;
        }
      },
      flight);
  if (first) throw std::runtime_error(in + ": flight " + std::to_string(flight) + " has no IMU rows");
  for (const recording::CommandRow& c : recording::read_commands(db, flight)) {
    const std::uint64_t t_us = c.stamp_ns / 1000;
    Bytes p;
    UlogWriter::put(p, t_us);
    UlogWriter::put(p, t_us);
    UlogWriter::put(p, std::uint16_t{0});
    for (std::size_t k = 0; k < 12; ++k) {
      UlogWriter::put(p, k < 4 ? static_cast<float>(c.u[k]) : std::numeric_limits<float>::quiet_NaN());
    }
    events.push_back({t_us, 2, 1, std::move(p)});
    ++stats.commands;
  }
  for (const recording::queries::DetectionRow& d : recording::queries::detections(db, flight)) {
    const std::uint64_t t_us = d.stamp_ns / 1000;
    const auto [condition, rotor] = label_parts(d.label);
    const auto [alarm_condition, alarm_rotor] =
        d.alarm ? label_parts(*d.alarm) : std::pair<std::uint8_t, std::uint8_t>{0, 0};
    float probabilities[21] = {};
    const std::size_t classes = std::min<std::size_t>(21, d.probabilities.size());
    std::copy_n(d.probabilities.begin(), classes, probabilities);
    Bytes p;
    UlogWriter::put(p, t_us);
    UlogWriter::put(p, d.seq);
    p.push_back(condition);
    p.push_back(rotor);
    p.push_back(d.state == "warming_up" ? 0 : d.state == "alarm" ? 2 : d.state == "grounded" ? 3 : 1);
    p.push_back(alarm_condition);
    p.push_back(alarm_rotor);
    p.push_back(static_cast<std::uint8_t>(classes));
    UlogWriter::put(p, static_cast<float>(d.margin));
    UlogWriter::put(p, d.latency_ns);
    for (float v : probabilities) UlogWriter::put(p, v);
    events.push_back({t_us, 3, 3, std::move(p)});
    ++stats.detections;
  }
  // The flight phase, at each change, as PX4's land detector says it.
  int landed = -1;
  for (const recording::EventRow& e : recording::events_of(db, {"spawned", "took_off", "landed", "crashed"}, flight)) {
    const auto airborne = labels::phase_of_event(e.kind, e.detail);
    if (!airborne) continue;
    const int now = *airborne ? 0 : 1;
    if (now == landed) continue;
    landed = now;
    const std::uint64_t t_us = e.stamp_ns / 1000;
    Bytes p;
    UlogWriter::put(p, t_us);
    p.push_back(0);  // freefall
    for (int k = 0; k < 3; ++k) p.push_back(static_cast<std::uint8_t>(now));  // ground_contact, maybe_landed, landed
    events.push_back({t_us, 4, 4, std::move(p)});
    ++stats.phases;
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const Event& a, const Event& b) { return a.t_us != b.t_us ? a.t_us < b.t_us : a.order < b.order; });

  const std::string tmp = path + ".tmp";
  try {
    UlogWriter w(tmp, events.front().t_us);
    for (const char* f : {kSensorCombined, kActuatorMotors, kTruth, kDetection, kLandDetected}) w.format(f);
    const auto text = [&](const std::string& key, const std::string& value) {
      w.info("char[" + std::to_string(value.size()) + "] " + key, value);
    };
    text("sys_name", "rotorguard");
    text("rotorguard_recording", std::filesystem::path(in).filename().string());
    text("rotorguard_flight", std::to_string(flight));
    text("rotorguard_label", label);
    if (!tag.empty()) text("rotorguard_tag", tag);
    w.parameter("IMU_INTEG_RATE", static_cast<std::int32_t>(std::lround(rate)));
    w.subscribe("sensor_combined");       // id 0
    w.subscribe("actuator_motors");       // id 1
    w.subscribe("rotorguard_truth");      // id 2
    w.subscribe("rotorguard_detection");  // id 3
    w.subscribe("vehicle_land_detected");  // id 4
    for (const Event& e : events) w.data(e.id, e.payload);
    w.close();
    stats.bytes += w.bytes();
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
  std::filesystem::rename(tmp, path);
  stats.files.push_back(path);
}

}  // namespace

UlogExportStats export_ulog(const std::string& in, const std::string& out, const std::vector<std::uint32_t>& flights) {
  const auto t0 = std::chrono::steady_clock::now();
  std::unique_ptr<SQLite::Database> db = recording::open_recording(in);
  UlogExportStats stats;
  try {
    std::vector<std::uint32_t> chosen = flights;
    if (chosen.empty()) chosen = recording::flights_with(*db, recording::Stream::kImu);
    if (chosen.empty()) throw std::runtime_error(in + ": no IMU rows: nothing to export");
    if (chosen.size() == 1) {
      write_flight(*db, in, chosen.front(), out, stats);
    } else {
      std::filesystem::create_directories(out);
      for (std::uint32_t f : chosen) {
        write_flight(*db, in, f, (std::filesystem::path(out) / ("flight-" + std::to_string(f) + ".ulg")).string(), stats);
      }
    }
  } catch (const SQLite::Exception& e) {
    throw std::runtime_error(in + ": " + e.what());
  }
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return stats;
}

}  // namespace rotorguard::exporter
