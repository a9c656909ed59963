#include "recording/queries.hpp"

#include <cstring>
#include <stdexcept>

namespace rotorguard::recording::queries {
namespace {

std::string flight_filter(const std::string& column, const std::vector<std::uint32_t>& flights) {
  if (flights.empty()) return "";
  std::string s = " WHERE " + column + " IN (";
  for (std::size_t i = 0; i < flights.size(); ++i) s += (i ? "," : "") + std::to_string(flights[i]);
  return s + ")";
}

std::optional<double> opt_real(const SQLite::Column& c) {
  return c.isNull() ? std::nullopt : std::optional<double>(c.getDouble());
}

// The acting time of an event table's rows (see acting_winds()).
std::string acting(const std::string& table, const std::string& columns, const std::vector<std::uint32_t>& flights) {
  return "SELECT flight, CASE WHEN t > 0 THEN ((a + t - 1) / t) * t + 1 ELSE a END AS at_ns, " + columns +
         " FROM (SELECT x.flight AS flight, x.event_id AS event_id, CAST(round(x.at * 1e9) AS INTEGER) AS a, "
         "CAST(round(1e9 / f.control_rate) AS INTEGER) AS t, x.* FROM " + table +
         " x LEFT JOIN flights f ON f.flight = x.flight" + flight_filter("x.flight", flights) +
         ") ORDER BY flight, at_ns, event_id";
}

}  // namespace

std::map<std::int64_t, FlightFacts> flight_facts(SQLite::Database& db) {
  std::map<std::int64_t, FlightFacts> flights;  // a row per vehicle: small
  SQLite::Statement q(db, "SELECT flight, payload, wind_speed, wind_direction, turbulence_w20, outcome FROM flights");
  while (q.executeStep()) {
    FlightFacts& f = flights[q.getColumn(0).getInt64()];
    f.payload = opt_real(q.getColumn(1));
    f.wind_speed = opt_real(q.getColumn(2));
    f.wind_direction = opt_real(q.getColumn(3));
    f.turbulence_w20 = opt_real(q.getColumn(4));
    if (!q.getColumn(5).isNull()) f.outcome = q.getColumn(5).getString();
  }
  return flights;
}

FlightHeader flight_header(SQLite::Database& db, std::uint32_t flight) {
  FlightHeader h;
  SQLite::Statement q(db, "SELECT imu_rate, label, tag FROM flights WHERE flight = ?");
  q.bind(1, static_cast<std::int64_t>(flight));
  if (q.executeStep()) {
    h.imu_rate_hz = q.getColumn(0).isNull() ? 0.0 : q.getColumn(0).getDouble();
    h.label = q.getColumn(1).getString();
    h.tag = q.getColumn(2).isNull() ? "" : q.getColumn(2).getString();
  }
  return h;
}

bool streams_indexed(SQLite::Database& db) {
  return db.execAndGet("SELECT count(*) FROM (SELECT name, type FROM sqlite_master UNION ALL SELECT name, type FROM "
                       "sqlite_temp_master) WHERE type='index' AND name IN "
                       "('imu_by_flight','ground_truth_by_flight','state_by_flight','motor_command_by_flight')")
             .getInt() == 4;
}

void require_imu(SQLite::Database& db, const std::string& path, const std::vector<std::uint32_t>& flights) {
  SQLite::Statement q(db, "SELECT EXISTS(SELECT 1 FROM imu WHERE flight=?)");
  for (std::uint32_t f : flights) {
    q.bind(1, static_cast<std::int64_t>(f));
    q.executeStep();
    const bool found = q.getColumn(0).getInt() != 0;
    q.reset();
    if (found) continue;
    std::string have;
    SQLite::Statement all(db, "SELECT DISTINCT flight FROM imu ORDER BY flight");
    while (all.executeStep()) have += (have.empty() ? "" : ", ") + all.getColumn(0).getString();
    throw std::runtime_error(path + ": flight " + std::to_string(f) + " has no IMU rows (flights with IMU rows: " +
                             (have.empty() ? "none" : have) + ")");
  }
}

std::map<std::int64_t, std::uint64_t> imu_counts(SQLite::Database& db, const std::vector<std::uint32_t>& flights) {
  std::map<std::int64_t, std::uint64_t> counts;
  SQLite::Statement q(db, "SELECT flight, COUNT(*) FROM imu" + flight_filter("flight", flights) + " GROUP BY flight");
  while (q.executeStep()) counts[q.getColumn(0).getInt64()] = static_cast<std::uint64_t>(q.getColumn(1).getInt64());
  return counts;
}

SQLite::Statement imu_with_truth(SQLite::Database& db, const std::vector<std::uint32_t>& flights) {
  return SQLite::Statement(db,
                           "SELECT i.flight, i.seq, i.stamp_ns, i.gyro_x, i.gyro_y, i.gyro_z, i.accel_x, i.accel_y, "
                           "i.accel_z, g.condition, g.rotor, g.severity FROM imu i LEFT JOIN ground_truth g "
                           "ON g.flight = i.flight AND g.seq = i.seq" +
                               flight_filter("i.flight", flights) + " ORDER BY i.flight, i.seq");
}

SQLite::Statement states(SQLite::Database& db, const std::vector<std::uint32_t>& flights) {
  return SQLite::Statement(db,
                           "SELECT flight, stamp_ns, position_n, position_e, position_d, velocity_n, velocity_e, "
                           "velocity_d, qw, qx, qy, qz, p, q, r, rotor_speed_1, rotor_speed_2, rotor_speed_3, "
                           "rotor_speed_4, battery_voltage, battery_current, wind_n, wind_e, wind_d, phase FROM state" +
                               flight_filter("flight", flights) + " ORDER BY flight, stamp_ns");
}

SQLite::Statement commands(SQLite::Database& db, const std::vector<std::uint32_t>& flights) {
  return SQLite::Statement(db, "SELECT flight, stamp_ns, u1, u2, u3, u4 FROM motor_command" +
                                   flight_filter("flight", flights) + " ORDER BY flight, stamp_ns");
}

SQLite::Statement acting_winds(SQLite::Database& db, const std::vector<std::uint32_t>& flights) {
  return SQLite::Statement(db, acting("wind_changes", "speed, direction, turbulence_w20", flights));
}

SQLite::Statement acting_gains(SQLite::Database& db, const std::vector<std::uint32_t>& flights) {
  return SQLite::Statement(db, acting("gain_switches", "name", flights));
}

std::vector<DetectionRow> detections(SQLite::Database& db, std::uint32_t flight) {
  std::vector<DetectionRow> out;
  SQLite::Statement q(db,
                      "SELECT seq, stamp_ns, label, margin, state, alarm, latency_ns, probabilities FROM detections "
                      "WHERE flight = ? ORDER BY stamp_ns, seq");
  q.bind(1, static_cast<std::int64_t>(flight));
  while (q.executeStep()) {
    DetectionRow d;
    d.seq = static_cast<std::uint64_t>(q.getColumn(0).getInt64());
    d.stamp_ns = static_cast<std::uint64_t>(q.getColumn(1).getInt64());
    d.label = q.getColumn(2).getString();
    d.margin = q.getColumn(3).getDouble();
    d.state = q.getColumn(4).getString();
    if (!q.getColumn(5).isNull()) d.alarm = q.getColumn(5).getString();
    d.latency_ns = q.getColumn(6).isNull() ? 0 : static_cast<std::uint64_t>(q.getColumn(6).getInt64());
    const SQLite::Column blob = q.getColumn(7);
    d.probabilities.resize(static_cast<std::size_t>(blob.getBytes()) / sizeof(float));
    if (!d.probabilities.empty()) std::memcpy(d.probabilities.data(), blob.getBlob(), d.probabilities.size() * sizeof(float));
    out.push_back(std::move(d));
  }
  return out;
}

}  // namespace rotorguard::recording::queries
