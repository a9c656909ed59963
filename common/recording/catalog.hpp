// What a recording says of its flights, read by every tool through these
// functions and no SQL of its own: each flight's row (label, outcome, how
// long it flew, turbulence, IMU rate), the flights an import could not
// label, the events of given kinds, each flight's first fault, and the IMU
// rows committed so far (a campaign's progress while the recorder writes).
#pragma once

#include <SQLiteCpp/SQLiteCpp.h>

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace rotorguard::recording {

struct FlightRow {
  std::uint32_t flight = 0;
  std::string label;    // "hover", "rotor 2 failure", ...
  std::string outcome;  // finished, crashed, sim_failed, unknown
  std::optional<double> end_s, turbulence_w20, imu_rate_hz;
};
// Every flight's row, in the file's order.
std::vector<FlightRow> flight_rows(SQLite::Database& db);

// The flights whose meta says they carry no label (meta "flight N labelled": no...).
std::set<std::uint32_t> unlabelled_flights(SQLite::Database& db);

struct EventRow {
  std::uint32_t flight = 0;
  std::uint64_t stamp_ns = 0;
  std::string kind, detail;
};
// The events of these kinds, by flight, stamp and the order written (none
// when the file has no events table).
// With `flight`: that flight's alone.
std::vector<EventRow> events_of(SQLite::Database& db, const std::vector<std::string>& kinds,
                                std::optional<std::uint32_t> flight = std::nullopt);

struct FirstFault {
  double onset_s = 0, severity = 0;
};
// Each flight's first fault: the earliest onset, the first written of equal ones.
std::map<std::uint32_t, FirstFault> first_faults(SQLite::Database& db);

// Per label, the flights and how many of them crashed, in label order.
std::vector<std::tuple<std::string, int, int>> flights_by_label(SQLite::Database& db);

// IMU rows the recorder has committed in the file at `path` so far; 0 before
// it has made the file.
std::uint64_t committed_imu_rows(const std::string& path);

}  // namespace rotorguard::recording
