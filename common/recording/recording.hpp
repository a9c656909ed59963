// A recording: one SQLite file (WAL) per run with a flights table and the
// streams, compact (chunks of column-encoded samples: the default) or a row
// per sample (streams.hpp says both and reads either). The writer takes the IDL samples as they come off DDS; the file is
// usable at every committed transaction, so a recorder killed mid-run leaves a
// valid file that holds every sample it committed (the commits table lists
// them; the compact writer holds each flight's newest back for a chunk, below).
//
// Tables (flight = vehicle_id; one recording is one run, vehicle ids are unique;
// imu, ground_truth, state and motor_command in the rows encoding, chunks in
// the compact one):
//   meta(key, value)                       format, created, complete, recorder
//   flights(flight, plant_id, seed, model, mass, payload, wind_speed, wind_direction,
//           turbulence_w20, gusts, start_n, start_e, start_d, duration, control_rate,
//           imu_rate, tag, scenario, label, gains, gains_at, outcome, end_time,
//           impact_speed, detail)
//   imu(flight, seq, stamp_ns, gyro_x..z, accel_x..z)          body FRD, SI
//   ground_truth(flight, seq, stamp_ns, condition, rotor, severity, condition_1..4,
//                effectiveness_1..4)       the label, and every rotor's own condition
//                                          and remaining effectiveness (NULL in rows
//                                          of older recordings: read from the label)
//   state(flight, stamp_ns, position_n/e/d, velocity_n/e/d, qw, qx, qy, qz, p, q, r,
//         rotor_speed_1..4, phase, battery_voltage, battery_current, wind_n/e/d)
//   motor_command(flight, stamp_ns, u1..u4)
//   events(flight, stamp_ns, kind, impact_speed, detail)
//   faults(flight, event_id, condition, rotor, severity, onset, duration, ramp,
//          vibration_force, dropout_mean, seed)
//   gain_switches(flight, event_id, at, name, gains_yaml)
//   wind_changes(flight, event_id, at, speed, direction, turbulence_w20, gusts)
//   scenarios(injector_id, name, seed, fault_events, gain_events, wind_events)
//   chunks(stream, flight, first_seq, last_seq, first_stamp_ns, last_stamp_ns, samples, data)
//   commits(id, wall_time, imu, ground_truth, state, motor_command, last_stamp_ns)
//   detections(flight, seq, stamp_ns, label, margin, state, alarm, latency_ns, probabilities)
//                                          rotorguard-inference's, as they came; label and alarm
//                                          as the paper writes them ("rotor 3 abrupt"), state
//                                          warming_up|nominal|alarm|grounded, probabilities float32 LE
//                                          in the model's class order
// Times in seconds (REAL) where they are settings, integer ns where they stamp samples.
#pragma once

#include <SQLiteCpp/SQLiteCpp.h>

#include <array>
#include <chrono>
#include <map>
#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "recording/chunk.hpp"
#include "recording/streams.hpp"

#include "Detection.h"
#include "Record.h"
#include "Scenario.h"
#include "FaultCommand.h"
#include "GainCommand.h"
#include "VehicleEvent.h"

namespace rotorguard::recording {

// Format 1: the rows encoding; 2: the compact one. This build reads and appends to both.
inline constexpr int kFormatVersion = 2;

struct RowCounts {
  std::uint64_t imu = 0, ground_truth = 0, state = 0, motor_command = 0, detections = 0;
  std::uint64_t total() const noexcept { return imu + ground_truth + state + motor_command + detections; }
};

class RecordingWriter {
 public:
  // Creates the file in `encoding`; refuses one that exists (a recording is
  // never overwritten). With `resume`, an existing recording is opened
  // instead and appended to in its own encoding (a recorder restarted after it was
  // killed): its every committed row stays, and a vehicle event delivered
  // again is not written twice. Every hole in a flight's IMU seqs is marked
  // by a `gaps` row (flight, the missing seqs, the stamps either side, and
  // why: 'recorder restart' for the first after a resume, else 'not
  // received': steps a real-time stream lost on the way). Opens the first
  // transaction.
  explicit RecordingWriter(const std::string& path, const std::string& recorder = "rotorguard-recorder",
                           bool resume = false, Encoding encoding = Encoding::kCompact);
  ~RecordingWriter();
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  void add(const rotorguard::RecordBatch& batch);
  void add(const rotorguard::FlightInfo& flight);
  void add(const rotorguard::VehicleEvent& event);
  void add(const rotorguard::FaultCommand& fault);
  void add(const rotorguard::GainCommand& gains);
  void add(const rotorguard::WindCommand& wind);
  void add(const rotorguard::ScenarioManifest& manifest);
  void add(const rotorguard::Detection& detection);

  // A gaps row that the writer cannot see in the seqs: time a log lost
  // (rotorguard-import: a logger dropout, a step far longer than the rate's).
  // from_seq..to_seq are the seqs missing (to_seq = from_seq - 1 when the
  // source numbered its samples without a hole), the stamps those either side.
  void add_gap(std::uint32_t flight, std::uint64_t from_seq, std::uint64_t to_seq, std::uint64_t after_stamp_ns,
               std::uint64_t before_stamp_ns, const std::string& reason);

  // An event of a log rotorguard did not write (rotorguard-import): any kind
  // (took_off, landed, armed, message, ...), each row kept, also two of one
  // kind at one stamp (a log's messages).
  void add_log_event(std::uint32_t flight, std::uint64_t stamp_ns, const std::string& kind, const std::string& detail);

  // A meta row (key, value), written with the next commit; replaces the key's value.
  void set_meta(const std::string& key, const std::string& value);

  // Ends the open transaction with its commits row and opens the next one; does
  // nothing when nothing was added since the last commit.
  void commit();
  // Commits, builds the indices and marks the recording complete.
  void close();
  // After an error: rolls the open transaction back and writes nothing more; the
  // file holds exactly the transactions committed before.
  void abandon() noexcept;

  const RowCounts& rows() const noexcept { return total_; }
  bool resumed() const noexcept { return resumed_; }
  // 'recorder restart' gaps rows written by this writer (the others are steps
  // a real-time stream lost, which the recorder counts itself)
  std::uint64_t gaps() const noexcept { return gaps_; }
  std::uint64_t commits() const noexcept { return commits_; }
  const std::string& path() const noexcept { return path_; }
  Encoding encoding() const noexcept { return encoding_; }

  // The compact encoding holds a flight's samples back for chunks: a commit
  // writes all four streams of each flight one of whose streams reached
  // kMinChunk samples or waited `hold` (wall time) since its first, or whose
  // flight ended (its crashed or finished event, the plant's final batch);
  // close() writes the rest. What a commit did not write is not in its
  // commits row: a recorder killed loses the samples it held back, at most
  // about `hold` of each flight's newest (the same span of each stream), as it
  // loses an uncommitted transaction; after --resume the hole shows as a gaps
  // row at the flight's next IMU sample (a flight that sent none after the
  // kill just ends early). A chunk never exceeds kChunkSamples.
  static constexpr std::size_t kMinChunk = 1024;
  static constexpr std::size_t kChunkSamples = 4096;
  void set_chunk_hold(double seconds) noexcept { hold_s_ = seconds; }

 private:
  struct Pending {
    chunk::Columns columns;
    std::chrono::steady_clock::time_point since;  // of its first sample
  };
  void add_compact(const rotorguard::RecordBatch& batch);
  Pending& pending(Stream s, std::uint32_t flight);
  void write_chunk(Stream s, std::uint32_t flight, Pending& p);
  // Every pending chunk (`all`), or those a commit writes (above).
  void write_chunks(bool all);
  void mark_last_phase(std::uint32_t flight, std::int64_t rowid, int phase);
  void ensure_flight(std::uint32_t id);
  void open_existing(const std::string& recorder);
  void create(const std::string& recorder);

  std::string path_;
  std::unique_ptr<SQLite::Database> db_;
  std::unique_ptr<SQLite::Transaction> tx_;
  Encoding encoding_ = Encoding::kCompact;
  // (stream, flight): samples not yet in a chunk
  std::map<std::pair<int, std::uint32_t>, Pending> pending_;
  std::unordered_set<std::uint32_t> ended_;  // flights that ended: a commit writes whatever of theirs is pending
  bool final_batch_ = false;                 // the plant's final batch came: the next commit writes all
  double hold_s_ = 5.0;
  std::unique_ptr<SQLite::Statement> chunk_, imu_, truth_, state_, state_phase_, command_, event_, log_event_, fault_, gain_, wind_, scenario_, detection_,
      flight_new_, flight_info_, flight_label_, flight_gains_, flight_outcome_, flight_scenario_, commit_, gap_;
  // Each flight's newest IMU sample (seq, stamp): a resumed file's from its
  // rows; and the flights whose first sample since the resume is to come.
  std::unordered_map<std::uint32_t, std::pair<std::uint64_t, std::uint64_t>> last_imu_;
  std::unordered_set<std::uint32_t> resuming_;
  bool resumed_ = false;
  std::uint64_t gaps_ = 0;
  RowCounts open_{}, total_{};
  // flight: the stamp of its newest state and where it is: its row (rows), its
  // chunk's row (compact), or 0 while it waits in pending_
  std::unordered_map<std::uint32_t, std::pair<std::uint64_t, std::int64_t>> last_state_;
  std::uint64_t last_stamp_ns_ = 0;
  std::uint64_t commits_ = 0;
  bool closed_ = false;
  bool dirty_ = true;  // rows added since the last commit (the first commit records the start)
};

// Opens a recording read-only; throws std::runtime_error naming the file if it
// is not one (no such file, not SQLite, no flights table, newer format).
std::unique_ptr<SQLite::Database> open_recording(const std::string& path);

// One flight's sensor streams and what the file says of it, read back in
// stamp order (rotorguard-fit's input).
struct FlightData {
  std::uint32_t flight = 0;
  double mass = 0;      // flights.mass [kg], payload included; 0 when the file does not say
  double imu_rate = 0;  // [Hz] as recorded
  std::string vehicle;  // the vehicle file as flown (meta "flight N vehicle"), or empty
  std::vector<std::uint64_t> imu_ns;
  std::vector<std::array<double, 6>> imu;  // gyro x, y, z [rad/s], specific force x, y, z [m/s^2], body FRD
  std::vector<std::uint64_t> command_ns;
  std::vector<std::array<double, 4>> commands;  // u1..u4, 0-1
  std::vector<std::pair<std::uint64_t, std::string>> events;  // (stamp, kind): took_off, landed, ...
};
// The flights of a recording, in id order.
std::vector<std::uint32_t> flight_ids(SQLite::Database& db);
// Throws std::runtime_error naming the flight when the file has no such flight.
FlightData read_flight(SQLite::Database& db, std::uint32_t flight);

// Recordings of disjoint flights (the shards of one campaign,
// rotorguard-campaign --shard) joined into a new one: every table's rows,
// each flight's meta ("flight N ..."), and "merged_from". Refuses an existing
// `out`, an input that is not a recording, and a flight in two inputs (naming
// both files); nothing is left at `out` after a refusal. Returns the flights
// merged.
std::size_t merge_recordings(const std::string& out, const std::vector<std::string>& inputs);

// A recording written again in `encoding` into a new file `out`: every table's
// rows, the meta (and "converted_from"), the streams re-encoded (rows to
// compact rounds each value to its column's resolution, streams.hpp). Refuses
// an existing `out`; leaves nothing there after a failure.
struct ConvertStats {
  Encoding from = Encoding::kRows;
  std::size_t flights = 0;
  std::uint64_t imu = 0;  // IMU samples written
};
ConvertStats convert_recording(const std::string& in, const std::string& out, Encoding encoding);

}  // namespace rotorguard::recording
