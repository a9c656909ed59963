#include "recording/catalog.hpp"

#include <cstdlib>
#include <tuple>

namespace rotorguard::recording {

std::vector<FlightRow> flight_rows(SQLite::Database& db) {
  std::vector<FlightRow> out;
  SQLite::Statement q(db, "SELECT flight, label, outcome, end_time, turbulence_w20, imu_rate FROM flights");
  const auto opt = [&](int c) { return q.getColumn(c).isNull() ? std::nullopt : std::optional<double>(q.getColumn(c).getDouble()); };
  while (q.executeStep()) {
    FlightRow r;
    r.flight = q.getColumn(0).getUInt();
    r.label = q.getColumn(1).getString();
    r.outcome = q.getColumn(2).getString();
    r.end_s = opt(3);
    r.turbulence_w20 = opt(4);
    r.imu_rate_hz = opt(5);
    out.push_back(std::move(r));
  }
  return out;
}

std::set<std::uint32_t> unlabelled_flights(SQLite::Database& db) {
  std::set<std::uint32_t> out;
  if (!db.tableExists("meta")) return out;
  SQLite::Statement m(db, "SELECT key, value FROM meta WHERE key LIKE 'flight % labelled'");
  while (m.executeStep()) {
    const std::string key = m.getColumn(0).getString();
    if (m.getColumn(1).getString().rfind("no", 0) == 0) {
      out.insert(static_cast<std::uint32_t>(std::strtoul(key.c_str() + 7, nullptr, 10)));
    }
  }
  return out;
}

std::vector<EventRow> events_of(SQLite::Database& db, const std::vector<std::string>& kinds,
                                std::optional<std::uint32_t> flight) {
  std::vector<EventRow> out;
  if (!db.tableExists("events") || kinds.empty()) return out;
  std::string in;
  for (std::size_t i = 0; i < kinds.size(); ++i) in += i ? ", ?" : "?";
  SQLite::Statement e(db, "SELECT flight, stamp_ns, kind, detail FROM events WHERE kind IN (" + in + ")" +
                              (flight ? " AND flight = ?" : "") + " ORDER BY flight, stamp_ns, rowid");
  for (std::size_t i = 0; i < kinds.size(); ++i) e.bind(static_cast<int>(i + 1), kinds[i]);
  if (flight) e.bind(static_cast<int>(kinds.size() + 1), static_cast<std::int64_t>(*flight));
  while (e.executeStep()) {
    out.push_back({e.getColumn(0).getUInt(), static_cast<std::uint64_t>(e.getColumn(1).getInt64()),
                   e.getColumn(2).getString(), e.getColumn(3).isNull() ? "" : e.getColumn(3).getString()});
  }
  return out;
}

std::map<std::uint32_t, FirstFault> first_faults(SQLite::Database& db) {
  std::map<std::uint32_t, FirstFault> out;
  SQLite::Statement q(db, "SELECT flight, onset, severity FROM faults ORDER BY flight, onset DESC, event_id DESC");
  while (q.executeStep()) {  // the last row per flight is its first fault
    out[q.getColumn(0).getUInt()] = {q.getColumn(1).getDouble(), q.getColumn(2).getDouble()};
  }
  return out;
}

std::vector<std::tuple<std::string, int, int>> flights_by_label(SQLite::Database& db) {
  std::vector<std::tuple<std::string, int, int>> out;
  SQLite::Statement q(db, "SELECT label, count(*), sum(outcome='crashed') FROM flights GROUP BY label ORDER BY label");
  while (q.executeStep()) out.emplace_back(q.getColumn(0).getString(), q.getColumn(1).getInt(), q.getColumn(2).getInt());
  return out;
}

std::uint64_t committed_imu_rows(const std::string& path) {
  try {
    SQLite::Database db(path, SQLite::OPEN_READONLY);
    return static_cast<std::uint64_t>(db.execAndGet("SELECT coalesce(sum(imu), 0) FROM commits").getInt64());
  } catch (const std::exception&) {
    return 0;
  }
}

}  // namespace rotorguard::recording
