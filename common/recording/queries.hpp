// A recording's streams as ordered queries, for the tools that stream a
// whole recording through a merge (the exporter): the SQL lives here, beside
// the schema it reads (recording.hpp), and nowhere else. Each function
// documents its statement's columns in order. `flights` empty: every flight.
//
// A compact recording's streams must be expanded first (expand_streams in
// streams.hpp): these read the rows encoding.
#pragma once

#include <SQLiteCpp/SQLiteCpp.h>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace rotorguard::recording::queries {

// Per flight what the export carries from its row.
struct FlightFacts {
  std::optional<double> payload, wind_speed, wind_direction, turbulence_w20;
  std::optional<std::string> outcome;
};
std::map<std::int64_t, FlightFacts> flight_facts(SQLite::Database& db);

// A flight's row for a log export: its IMU rate (0 unknown), label ("hover"
// when it has no row) and tag.
struct FlightHeader {
  double imu_rate_hz = 0;
  std::string label = "hover", tag;
};
FlightHeader flight_header(SQLite::Database& db, std::uint32_t flight);

// True when the four streams have their per-flight indices (a recording's
// own, or the TEMP tables of an expanded compact one).
bool streams_indexed(SQLite::Database& db);

// Throws std::runtime_error naming `path` and the flights that have IMU rows
// when one of `flights` has none.
void require_imu(SQLite::Database& db, const std::string& path, const std::vector<std::uint32_t>& flights);

// IMU rows per flight.
std::map<std::int64_t, std::uint64_t> imu_counts(SQLite::Database& db, const std::vector<std::uint32_t>& flights);

// flight, seq, stamp_ns, gyro_x, gyro_y, gyro_z, accel_x, accel_y, accel_z,
// condition, rotor, severity (the last three NULL without a ground_truth
// row), ordered by flight, seq.
SQLite::Statement imu_with_truth(SQLite::Database& db, const std::vector<std::uint32_t>& flights);

// flight, stamp_ns, position_n, position_e, position_d, velocity_n,
// velocity_e, velocity_d, qw, qx, qy, qz, p, q, r, rotor_speed_1..4,
// battery_voltage, battery_current, wind_n, wind_e, wind_d, phase; ordered by
// flight, stamp_ns.
SQLite::Statement states(SQLite::Database& db, const std::vector<std::uint32_t>& flights);

// flight, stamp_ns, u1, u2, u3, u4; ordered by flight, stamp_ns.
SQLite::Statement commands(SQLite::Database& db, const std::vector<std::uint32_t>& flights);

// A wind change or a gain switch at `at` acts from the first control step
// that starts at or after it, t_k = ceil(at / T) T, on the samples after t_k
// (stamps in (t_k, t_k + T] belong to that step): at_ns below is t_k + 1 ns,
// the key of a "latest at or before the stamp" merge; without the flight's
// control rate, `at` itself. Ordered by flight, at_ns, event_id.
// flight, at_ns, speed, direction, turbulence_w20:
SQLite::Statement acting_winds(SQLite::Database& db, const std::vector<std::uint32_t>& flights);
// flight, at_ns, name:
SQLite::Statement acting_gains(SQLite::Database& db, const std::vector<std::uint32_t>& flights);

// A flight's detections in stamp order (a recorder with --detections, or an import).
struct DetectionRow {
  std::uint64_t seq = 0, stamp_ns = 0;
  std::string label, state;           // state: warming_up, ok, alarm, grounded
  std::optional<std::string> alarm;   // the alarm's label, if one is raised
  double margin = 0;
  std::uint64_t latency_ns = 0;       // 0 when unknown
  std::vector<float> probabilities;   // per class
};
std::vector<DetectionRow> detections(SQLite::Database& db, std::uint32_t flight);

}  // namespace rotorguard::recording::queries
