// A recording's four sample streams (IMU, ground truth, vehicle state, motor
// commands), read alike from either encoding:
//   rows     (format 1) one SQLite row per sample in the tables imu,
//            ground_truth, state and motor_command, values as float64;
//   compact  (format 2, the default) chunks of column-encoded samples in the
//            `chunks` table (chunk.hpp): about 12 bytes per IMU sample with its
//            ground truth, 18 per state, 5 per command.
//
//   chunks(stream, flight, first_seq, last_seq, first_stamp_ns, last_stamp_ns, samples, data)
//     stream 'imu':           ints seq, stamp_ns; reals gyro x,y,z (2^-17 rad/s),
//                             specific force x,y,z (2^-14 m/s^2)
//     stream 'ground_truth':  ints seq, stamp_ns; reals severity, rotor 1-4's remaining
//                             effectiveness (2^-20); codes condition, rotor, rotor 1-4's condition
//     stream 'state':         ints stamp_ns; reals position n,e,d, velocity n,e,d
//                             (2^-16 m, m/s), qw,qx,qy,qz (2^-24), p,q,r (2^-17 rad/s),
//                             rotor speeds 1-4 (2^-10 rad/s), battery voltage (2^-14 V)
//                             and current (2^-12 A), wind n,e,d (2^-14 m/s); codes phase
//     stream 'motor_command': ints stamp_ns; reals u1..u4 (2^-20)
//   first_seq/last_seq are NULL for state and motor_command.
// Condition codes are dynamics::FaultCondition's, phase codes
// rotorguard::FlightPhase's (landed, airborne, crashed, finished).
//
// Everything outside common/recording reads the streams through these
// functions, never with SQL of its own: so that both encodings read alike.
#pragma once

#include <SQLiteCpp/SQLiteCpp.h>

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "recording/chunk.hpp"

namespace rotorguard::recording {

enum class Stream { kImu, kGroundTruth, kState, kMotorCommand };
const char* stream_name(Stream s);

enum class Encoding { kRows, kCompact };
const char* encoding_name(Encoding e);
// "rows" or "compact"; throws std::invalid_argument naming the text otherwise.
Encoding parse_encoding(const std::string& text);
// The file's encoding (format 1: rows, format 2: compact).
Encoding encoding_of(SQLite::Database& db);

struct ImuRow {
  std::uint64_t seq = 0, stamp_ns = 0;
  std::array<double, 6> v{};  // gyro x, y, z [rad/s], specific force x, y, z [m/s^2], body FRD
};
struct TruthRow {
  std::uint64_t seq = 0, stamp_ns = 0;
  int condition = 0;  // dynamics::FaultCondition: the vehicle's label, with its rotor
  int rotor = 0;
  double severity = 0;
  // Every rotor's own condition and remaining effectiveness (dynamics::FaultLabel);
  // a recording from before they were recorded: from the label (its rotor's
  // condition, the rest hover; a stabilize at its full severity).
  std::array<int, 4> conditions{};
  std::array<double, 4> effectiveness{1.0, 1.0, 1.0, 1.0};
};
// A label's per-rotor state as TruthRow says for recordings without one.
void per_rotor_from_label(TruthRow& t);
struct StateRow {
  std::uint64_t stamp_ns = 0;
  // position n,e,d, velocity n,e,d, qw,qx,qy,qz, p,q,r, rotor speeds 1-4,
  // battery voltage, battery current, wind n,e,d
  std::array<double, 22> v{};
  int phase = 0;  // rotorguard::FlightPhase
};
struct CommandRow {
  std::uint64_t stamp_ns = 0;
  std::array<double, 4> u{};
};

// The names of StateRow::v's columns as the rows encoding has them.
extern const std::array<const char*, 22> kStateColumns;
// "landed", "airborne", "crashed", "finished"; parse returns -1 for others.
const char* phase_name(int phase);
int parse_phase(const std::string& name);

// IMU samples with their ground truth (matched by seq; `truth[i]` is null
// where the file has none for imu[i], and valid during the call), flight by
// flight in id order, each in seq order. `only`: that flight alone.
using ImuScan = std::function<void(std::uint32_t flight, const std::vector<ImuRow>& imu,
                                   const std::vector<const TruthRow*>& truth)>;
void scan_imu(SQLite::Database& db, const ImuScan& fn, std::optional<std::uint32_t> only = {});
// Without the ground truth: faster where it is not wanted.
void scan_imu_only(SQLite::Database& db, const std::function<void(std::uint32_t, const std::vector<ImuRow>&)>& fn,
                   std::optional<std::uint32_t> only = {});
void scan_truth(SQLite::Database& db, const std::function<void(std::uint32_t, const std::vector<TruthRow>&)>& fn,
                std::optional<std::uint32_t> only = {});
// Flight by flight in id order, each in stamp order.
void scan_states(SQLite::Database& db, const std::function<void(std::uint32_t, const std::vector<StateRow>&)>& fn,
                 std::optional<std::uint32_t> only = {});
void scan_commands(SQLite::Database& db,
                   const std::function<void(std::uint32_t, const std::vector<CommandRow>&)>& fn,
                   std::optional<std::uint32_t> only = {});

// One flight's samples.
std::vector<ImuRow> read_imu(SQLite::Database& db, std::uint32_t flight);
std::vector<StateRow> read_states(SQLite::Database& db, std::uint32_t flight);
std::vector<CommandRow> read_commands(SQLite::Database& db, std::uint32_t flight);

// Samples of a stream in the file (`only`: of that flight).
std::uint64_t count_samples(SQLite::Database& db, Stream s, std::optional<std::uint32_t> only = {});
// The flights with samples of the stream, in id order.
std::vector<std::uint32_t> flights_with(SQLite::Database& db, Stream s);

// For SQL of one's own on a compact recording: TEMP tables imu, ground_truth,
// state and motor_command with the rows encoding's columns, filled from the
// chunks, on this connection only (the file is not written). Does nothing on
// a rows recording, whose tables are there already. `flights`: those alone
// (all when empty).
void expand_streams(SQLite::Database& db, const std::vector<std::uint32_t>& flights = {});

namespace detail {
// A stream's shape in the compact encoding.
struct Shape {
  int ints, reals, codes;
  std::vector<int> exponents;
};
const Shape& shape(Stream s);
}  // namespace detail

}  // namespace rotorguard::recording
