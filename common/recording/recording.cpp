#include "recording/recording.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <map>
#include <optional>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <stdexcept>

#include "dynamics/rotor_fault.hpp"

namespace rotorguard::recording {
namespace {

constexpr const char* kSchema = R"sql(
CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT);
CREATE TABLE flights(
  flight INTEGER PRIMARY KEY, plant_id INTEGER, seed INTEGER, model TEXT, mass REAL, payload REAL,
  wind_speed REAL, wind_direction REAL, turbulence_w20 REAL, gusts INTEGER,
  start_n REAL, start_e REAL, start_d REAL, duration REAL, control_rate REAL, imu_rate REAL, tag TEXT,
  scenario TEXT, label TEXT NOT NULL DEFAULT 'hover', gains TEXT, gains_at REAL,
  outcome TEXT NOT NULL DEFAULT 'unknown', end_time REAL, impact_speed REAL, detail TEXT);
CREATE TABLE events(flight INTEGER, stamp_ns INTEGER, kind TEXT, impact_speed REAL, detail TEXT);
CREATE TABLE faults(flight INTEGER, event_id INTEGER, condition TEXT, rotor INTEGER, severity REAL,
  onset REAL, duration REAL, ramp REAL, vibration_force REAL, dropout_mean REAL, seed INTEGER,
  PRIMARY KEY(flight, event_id));
CREATE TABLE gain_switches(flight INTEGER, event_id INTEGER, at REAL, name TEXT, gains_yaml TEXT,
  PRIMARY KEY(flight, event_id));
CREATE TABLE wind_changes(flight INTEGER, event_id INTEGER, at REAL, speed REAL, direction REAL,
  turbulence_w20 REAL, gusts TEXT, PRIMARY KEY(flight, event_id));
CREATE TABLE scenarios(injector_id INTEGER PRIMARY KEY, name TEXT, seed INTEGER,
  fault_events INTEGER, gain_events INTEGER, wind_events INTEGER);
CREATE TABLE commits(id INTEGER PRIMARY KEY, wall_time TEXT, imu INTEGER, ground_truth INTEGER, state INTEGER,
  motor_command INTEGER, last_stamp_ns INTEGER);
CREATE TABLE detections(flight INTEGER, seq INTEGER, stamp_ns INTEGER, label TEXT, margin REAL, state TEXT,
  alarm TEXT, latency_ns INTEGER, probabilities BLOB,
  condition_1 TEXT, condition_2 TEXT, condition_3 TEXT, condition_4 TEXT,
  effectiveness_1 REAL, effectiveness_2 REAL, effectiveness_3 REAL, effectiveness_4 REAL);
)sql";

// The streams in the rows encoding: a row per sample.
constexpr const char* kRowStreams = R"sql(
CREATE TABLE imu(flight INTEGER, seq INTEGER, stamp_ns INTEGER,
  gyro_x REAL, gyro_y REAL, gyro_z REAL, accel_x REAL, accel_y REAL, accel_z REAL);
CREATE TABLE ground_truth(flight INTEGER, seq INTEGER, stamp_ns INTEGER,
  condition TEXT, rotor INTEGER, severity REAL,
  condition_1 TEXT, condition_2 TEXT, condition_3 TEXT, condition_4 TEXT,
  effectiveness_1 REAL, effectiveness_2 REAL, effectiveness_3 REAL, effectiveness_4 REAL);
CREATE TABLE state(flight INTEGER, stamp_ns INTEGER,
  position_n REAL, position_e REAL, position_d REAL, velocity_n REAL, velocity_e REAL, velocity_d REAL,
  qw REAL, qx REAL, qy REAL, qz REAL, p REAL, q REAL, r REAL,
  rotor_speed_1 REAL, rotor_speed_2 REAL, rotor_speed_3 REAL, rotor_speed_4 REAL,
  phase TEXT, battery_voltage REAL, battery_current REAL, wind_n REAL, wind_e REAL, wind_d REAL);
CREATE TABLE motor_command(flight INTEGER, stamp_ns INTEGER, u1 REAL, u2 REAL, u3 REAL, u4 REAL);
)sql";

// The streams in the compact encoding (streams.hpp): a row per chunk, indexed
// from the start (a chunk holds up to 4096 samples: the index stays small).
constexpr const char* kChunkStreams = R"sql(
CREATE TABLE chunks(stream TEXT, flight INTEGER, first_seq INTEGER, last_seq INTEGER,
  first_stamp_ns INTEGER, last_stamp_ns INTEGER, samples INTEGER, data BLOB);
CREATE INDEX chunks_by_flight ON chunks(stream, flight, first_stamp_ns);
)sql";

// Samples a recording lacks inside a flight: a recorder killed and restarted
// with --resume ('recorder restart'), or steps of a real-time stream that
// never arrived ('not received'). from/to: the missing seqs; after/before:
// the stamps of the samples either side.
constexpr const char* kGaps = R"sql(
CREATE TABLE IF NOT EXISTS gaps(flight INTEGER, from_seq INTEGER, to_seq INTEGER, after_stamp_ns INTEGER,
  before_stamp_ns INTEGER, reason TEXT, wall_time TEXT);
)sql";

constexpr const char* kIndices = R"sql(
CREATE INDEX IF NOT EXISTS detections_by_flight ON detections(flight, stamp_ns);
)sql";
constexpr const char* kRowIndices = R"sql(
CREATE INDEX IF NOT EXISTS imu_by_flight ON imu(flight, seq);
CREATE INDEX IF NOT EXISTS ground_truth_by_flight ON ground_truth(flight, seq);
CREATE INDEX IF NOT EXISTS state_by_flight ON state(flight, stamp_ns);
CREATE INDEX IF NOT EXISTS motor_command_by_flight ON motor_command(flight, stamp_ns);
)sql";

const char* phase_name(rotorguard::FlightPhase p) {
  switch (p) {
    case rotorguard::PHASE_LANDED: return "landed";
    case rotorguard::PHASE_AIRBORNE: return "airborne";
    case rotorguard::PHASE_CRASHED: return "crashed";
    case rotorguard::PHASE_FINISHED: return "finished";
  }
  return "?";
}

const char* event_name(rotorguard::VehicleEventKind k) {
  switch (k) {
    case rotorguard::EVENT_SPAWNED: return "spawned";
    case rotorguard::EVENT_TOOK_OFF: return "took_off";
    case rotorguard::EVENT_LANDED: return "landed";
    case rotorguard::EVENT_CRASHED: return "crashed";
    case rotorguard::EVENT_FINISHED: return "finished";
    case rotorguard::EVENT_FAILSAFE: return "failsafe";
    case rotorguard::EVENT_COMMANDS_BACK: return "commands_back";
    case rotorguard::EVENT_SIM_FAILED: return "sim_failed";
    case rotorguard::EVENT_REACTION: return "reaction";
    case rotorguard::EVENT_REACTION_RELEASED: return "reaction_released";
  }
  return "?";
}

// The name of a condition code as a file holds it; null for one outside the six.
const char* condition_text(int code) {
  return code >= 0 && code <= static_cast<int>(dynamics::FaultCondition::kFailure)
             ? dynamics::condition_name(static_cast<dynamics::FaultCondition>(code))
             : nullptr;
}

const char* condition(rotorguard::FaultCondition c) {
  return dynamics::condition_name(static_cast<dynamics::FaultCondition>(static_cast<int>(c)));
}

std::string now_utc() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

double ns_to_s(std::uint64_t ns) { return static_cast<double>(ns) * 1e-9; }
std::int64_t i64(std::uint64_t v) { return static_cast<std::int64_t>(v); }

}  // namespace

RecordingWriter::RecordingWriter(const std::string& path, const std::string& recorder, bool resume,
                                 Encoding encoding)
    : path_(path), encoding_(encoding) {
  if (std::filesystem::exists(path)) {
    if (!resume) {
      throw std::runtime_error(path + ": exists; a recording is never overwritten (choose another --out, or "
                               "--resume to append to it)");
    }
    open_existing(recorder);
  } else {
    create(recorder);
  }
  auto prep = [&](const char* sql) { return std::make_unique<SQLite::Statement>(*db_, sql); };
  if (encoding_ == Encoding::kRows) {
    imu_ = prep("INSERT INTO imu VALUES(?,?,?,?,?,?,?,?,?)");
    truth_ = prep("INSERT INTO ground_truth VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
    state_ = prep("INSERT INTO state VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
    command_ = prep("INSERT INTO motor_command VALUES(?,?,?,?,?,?)");
    state_phase_ = prep("UPDATE state SET phase=?2 WHERE rowid=?1");
  } else {
    chunk_ = prep("INSERT INTO chunks VALUES(?,?,?,?,?,?,?,?)");
  }
  // Latched events come again to a restarted recorder: once each.
  log_event_ = prep("INSERT INTO events VALUES (?1, ?2, ?3, NULL, ?4)");
  event_ = prep("INSERT INTO events SELECT ?1,?2,?3,?4,?5 WHERE NOT EXISTS "
                "(SELECT 1 FROM events WHERE flight=?1 AND stamp_ns=?2 AND kind=?3)");
  detection_ = prep(
      "INSERT INTO detections(flight, seq, stamp_ns, label, margin, state, alarm, latency_ns, probabilities, "
      "condition_1, condition_2, condition_3, condition_4, effectiveness_1, effectiveness_2, effectiveness_3, "
      "effectiveness_4) VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
  fault_ = prep("INSERT OR REPLACE INTO faults VALUES(?,?,?,?,?,?,?,?,?,?,?)");
  gain_ = prep("INSERT OR REPLACE INTO gain_switches VALUES(?,?,?,?,?)");
  wind_ = prep("INSERT OR REPLACE INTO wind_changes VALUES(?,?,?,?,?,?,?)");
  scenario_ = prep("INSERT OR REPLACE INTO scenarios VALUES(?,?,?,?,?,?)");
  flight_new_ = prep("INSERT OR IGNORE INTO flights(flight) VALUES(?)");
  flight_info_ = prep(
      "UPDATE flights SET plant_id=?2, seed=?3, model=?4, mass=?5, payload=?6, wind_speed=?7, wind_direction=?8, "
      "turbulence_w20=?9, gusts=?10, start_n=?11, start_e=?12, start_d=?13, duration=?14, control_rate=?15, "
      "imu_rate=?16, tag=?17 WHERE flight=?1");
  // The flight's label is its first fault's (by onset).
  flight_label_ = prep(
      "UPDATE flights SET label=(SELECT CASE WHEN condition='hover' THEN 'hover' ELSE "
      "'rotor ' || rotor || ' ' || replace(condition, '_', ' ') END FROM faults WHERE flight=?1 "
      "ORDER BY onset, event_id LIMIT 1) WHERE flight=?1");
  flight_gains_ = prep(
      "UPDATE flights SET gains=(SELECT name FROM gain_switches WHERE flight=?1 ORDER BY at LIMIT 1), "
      "gains_at=(SELECT min(at) FROM gain_switches WHERE flight=?1) WHERE flight=?1");
  flight_outcome_ = prep("UPDATE flights SET outcome=?2, end_time=?3, impact_speed=?4, detail=?5 WHERE flight=?1");
  flight_scenario_ = prep("UPDATE flights SET scenario=?1 WHERE scenario IS NULL");
  commit_ = prep("INSERT INTO commits(wall_time, imu, ground_truth, state, motor_command, last_stamp_ns) "
                 "VALUES(?,?,?,?,?,?)");
  gap_ = prep("INSERT INTO gaps VALUES(?,?,?,?,?,?,?)");
  tx_ = std::make_unique<SQLite::Transaction>(*db_);
}

void RecordingWriter::open_existing(const std::string& recorder) {
  try {
    db_ = std::make_unique<SQLite::Database>(path_, SQLite::OPEN_READWRITE);
    db_->setBusyTimeout(10000);
    SQLite::Statement q(*db_, "SELECT value FROM meta WHERE key='format'");
    if (!q.executeStep()) throw std::runtime_error("no format entry in its meta table");
    const int format = std::stoi(q.getColumn(0).getString());
    if (format < 1 || format > kFormatVersion) {
      throw std::runtime_error("format " + std::to_string(format) + ", this build appends to formats 1-" +
                               std::to_string(kFormatVersion) + " only");
    }
    encoding_ = format >= 2 ? Encoding::kCompact : Encoding::kRows;
  } catch (const std::exception& e) {
    throw std::runtime_error(path_ + ": cannot resume it: not a rotorguard recording (" + e.what() + ")");
  }
  db_->exec("PRAGMA journal_mode=WAL");
  db_->exec("PRAGMA synchronous=NORMAL");
  SQLite::Transaction tx(*db_);
  db_->exec(kGaps);
  if (encoding_ == Encoding::kRows &&
      db_->execAndGet("SELECT count(*) FROM pragma_table_info('ground_truth') WHERE name = 'effectiveness_4'").getInt() == 0) {
    // A rows recording from before the per-rotor truth: its columns added
    // (NULL in the rows before: readers take those from the label).
    for (const char* c : {"condition_1 TEXT", "condition_2 TEXT", "condition_3 TEXT", "condition_4 TEXT",
                          "effectiveness_1 REAL", "effectiveness_2 REAL", "effectiveness_3 REAL", "effectiveness_4 REAL"})
      db_->exec(std::string("ALTER TABLE ground_truth ADD COLUMN ") + c);
  }
  if (db_->execAndGet("SELECT count(*) FROM pragma_table_info('detections') WHERE name = 'effectiveness_4'").getInt() == 0) {
    // Detections from before each rotor's state: its columns added (NULL before).
    for (const char* c : {"condition_1 TEXT", "condition_2 TEXT", "condition_3 TEXT", "condition_4 TEXT",
                          "effectiveness_1 REAL", "effectiveness_2 REAL", "effectiveness_3 REAL", "effectiveness_4 REAL"})
      db_->exec(std::string("ALTER TABLE detections ADD COLUMN ") + c);
  }
  db_->exec("UPDATE meta SET value='0' WHERE key='complete'");
  db_->exec("INSERT INTO meta VALUES('resumed', '0') ON CONFLICT(key) DO NOTHING");
  db_->exec("UPDATE meta SET value=CAST(value AS INTEGER) + 1 WHERE key='resumed'");
  SQLite::Statement who(*db_, "INSERT OR REPLACE INTO meta VALUES('last_resume', ?)");
  who.bind(1, now_utc() + " by " + recorder);
  who.exec();
  tx.commit();
  // Where each flight's IMU stopped, and its last state row (the final
  // batch marks it).
  const bool compact = encoding_ == Encoding::kCompact;
  SQLite::Statement last(*db_, compact ? "SELECT flight, max(last_seq), max(last_stamp_ns) FROM chunks WHERE "
                                         "stream = 'imu' GROUP BY flight"
                                       : "SELECT flight, max(seq), max(stamp_ns) FROM imu GROUP BY flight");
  while (last.executeStep()) {
    const auto flight = static_cast<std::uint32_t>(last.getColumn(0).getInt64());
    last_imu_[flight] = {static_cast<std::uint64_t>(last.getColumn(1).getInt64()),
                         static_cast<std::uint64_t>(last.getColumn(2).getInt64())};
    resuming_.insert(flight);
  }
  SQLite::Statement st(*db_, compact ? "SELECT flight, last_stamp_ns, max(rowid) FROM chunks WHERE stream = "
                                       "'state' GROUP BY flight"
                                     : "SELECT flight, stamp_ns, max(rowid) FROM state GROUP BY flight");
  while (st.executeStep()) {
    last_state_[static_cast<std::uint32_t>(st.getColumn(0).getInt64())] = {
        static_cast<std::uint64_t>(st.getColumn(1).getInt64()), st.getColumn(2).getInt64()};
  }
  resumed_ = true;
}

void RecordingWriter::create(const std::string& recorder) {
  const std::string& path = path_;
  try {
    db_ = std::make_unique<SQLite::Database>(path, SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE);
  } catch (const SQLite::Exception& e) {
    throw std::runtime_error(path + ": cannot create the recording: " + e.what());
  }
  // Readers (an export, the campaign's progress bar, a test peeking) may hold
  // a lock for a moment: wait for it, also for the journal mode's change
  // just below, which a reader that opened the new file would otherwise
  // make fail at once ("database is locked", seen in CI).
  db_->setBusyTimeout(10000);
  db_->exec("PRAGMA journal_mode=WAL");
  // WAL with synchronous=NORMAL: a committed transaction survives the process
  // being killed; only a power cut can lose the last ones, never the file.
  db_->exec("PRAGMA synchronous=NORMAL");
  {
    SQLite::Transaction tx(*db_);
    db_->exec(kSchema);
    db_->exec(encoding_ == Encoding::kRows ? kRowStreams : kChunkStreams);
    db_->exec(kGaps);
    SQLite::Statement meta(*db_, "INSERT INTO meta VALUES(?, ?)");
    for (const auto& [k, v] : {std::pair<std::string, std::string>{"format", encoding_ == Encoding::kRows ? "1" : "2"},
                               {"encoding", encoding_name(encoding_)},
                               {"created", now_utc()}, {"recorder", recorder}, {"complete", "0"}}) {
      meta.bind(1, k);
      meta.bind(2, v);
      meta.exec();
      meta.reset();
    }
    tx.commit();
  }
}

RecordingWriter::~RecordingWriter() {
  if (closed_) return;
  try {
    close();
  } catch (...) {
    // A destructor must not throw; what was committed stays in the file.
  }
}

void RecordingWriter::ensure_flight(std::uint32_t id) {
  flight_new_->bind(1, static_cast<std::int64_t>(id));
  flight_new_->exec();
  flight_new_->reset();
}

void RecordingWriter::add(const rotorguard::RecordBatch& b) {
  dirty_ = true;
  for (const rotorguard::ImuSample& s : b.imu()) {
    {
      // A hole in the flight's seqs, its first ones included (a reader that
      // matched late): said so in the file.
      const auto it = last_imu_.find(s.vehicle_id());
      const bool known = it != last_imu_.end();
      const bool after_resume = !resuming_.empty() && resuming_.erase(s.vehicle_id()) > 0;
      if (!known || s.seq() > it->second.first) {
        const std::uint64_t from_seq = known ? it->second.first + 1 : 0, after_stamp = known ? it->second.second : 0;
        if (s.seq() > from_seq) {
          SQLite::Statement& g = *gap_;
          g.bind(1, static_cast<std::int64_t>(s.vehicle_id()));
          g.bind(2, i64(from_seq));
          g.bind(3, i64(s.seq() - 1));
          g.bind(4, i64(after_stamp));
          g.bind(5, i64(s.stamp_ns()));
          g.bind(6, after_resume ? "recorder restart" : "not received");
          g.bind(7, now_utc());
          g.exec();
          g.reset();
          if (after_resume) ++gaps_;
        }
        last_imu_[s.vehicle_id()] = {s.seq(), s.stamp_ns()};
      }
    }
    if (encoding_ == Encoding::kCompact) continue;  // add_compact() writes it
    SQLite::Statement& q = *imu_;
    q.bind(1, static_cast<std::int64_t>(s.vehicle_id()));
    q.bind(2, i64(s.seq()));
    q.bind(3, i64(s.stamp_ns()));
    for (int i = 0; i < 3; ++i) q.bind(4 + i, s.gyro()[i]);
    for (int i = 0; i < 3; ++i) q.bind(7 + i, s.specific_force()[i]);
    q.exec();
    q.reset();
  }
  if (encoding_ == Encoding::kCompact) {
    add_compact(b);
    return;
  }
  for (const rotorguard::GroundTruth& t : b.truth()) {
    SQLite::Statement& q = *truth_;
    q.bind(1, static_cast<std::int64_t>(t.vehicle_id()));
    q.bind(2, i64(t.seq()));
    q.bind(3, i64(t.stamp_ns()));
    q.bind(4, condition(t.condition()));
    q.bind(5, static_cast<int>(t.rotor()));
    q.bind(6, t.severity());
    for (std::size_t k = 0; k < 4; ++k) {
      q.bind(7 + int(k), condition(t.rotor_conditions()[k]));
      q.bind(11 + int(k), t.rotor_effectiveness()[k]);
    }
    q.exec();
    q.reset();
  }
  for (const rotorguard::VehicleState& s : b.states()) {
    // The final batch restates the last step's states with their end phase:
    // mark that row instead of writing a second one for the same stamp.
    auto last = last_state_.find(s.vehicle_id());
    if (b.last() && last != last_state_.end() && last->second.first == s.stamp_ns()) {
      state_phase_->bind(1, last->second.second);
      state_phase_->bind(2, phase_name(s.phase()));
      state_phase_->exec();
      state_phase_->reset();
      continue;
    }
    SQLite::Statement& q = *state_;
    q.bind(1, static_cast<std::int64_t>(s.vehicle_id()));
    q.bind(2, i64(s.stamp_ns()));
    int k = 3;
    for (double v : s.position()) q.bind(k++, v);
    for (double v : s.velocity()) q.bind(k++, v);
    for (double v : s.attitude()) q.bind(k++, v);
    for (double v : s.angular_velocity()) q.bind(k++, v);
    for (double v : s.rotor_speed()) q.bind(k++, v);
    q.bind(k++, phase_name(s.phase()));
    q.bind(k++, s.battery_voltage());
    q.bind(k++, s.battery_current());
    for (double v : s.wind_velocity()) q.bind(k++, v);
    q.exec();
    q.reset();
    last_state_[s.vehicle_id()] = {s.stamp_ns(), db_->getLastInsertRowid()};
    ++open_.state;
  }
  for (const rotorguard::MotorCommand& c : b.commands()) {
    SQLite::Statement& q = *command_;
    q.bind(1, static_cast<std::int64_t>(c.vehicle_id()));
    q.bind(2, i64(c.stamp_ns()));
    for (int i = 0; i < 4; ++i) q.bind(3 + i, c.command()[i]);
    q.exec();
    q.reset();
  }
  open_.imu += b.imu().size();
  open_.ground_truth += b.truth().size();
  open_.motor_command += b.commands().size();
  last_stamp_ns_ = std::max(last_stamp_ns_, b.stamp_ns());
}

RecordingWriter::Pending& RecordingWriter::pending(Stream s, std::uint32_t flight) {
  auto [it, fresh] = pending_.try_emplace({static_cast<int>(s), flight});
  if (fresh) {
    const detail::Shape& sh = detail::shape(s);
    it->second.columns = chunk::Columns(sh.ints, sh.reals, sh.codes);
  }
  if (it->second.columns.samples == 0) it->second.since = std::chrono::steady_clock::now();
  return it->second;
}

namespace {

// Writes the samples of `c` as one chunks row (through `insert`, "INSERT INTO
// chunks VALUES(?x8)") and clears them; nothing when there are none.
void insert_chunk(SQLite::Statement& insert, Stream s, std::uint32_t flight, chunk::Columns& c) {
  if (c.samples == 0) return;
  const bool sequenced = s == Stream::kImu || s == Stream::kGroundTruth;
  const std::vector<std::int64_t>& stamps = c.ints[sequenced ? 1 : 0];
  const std::string blob = chunk::encode(c, detail::shape(s).exponents);
  SQLite::Statement& q = insert;
  q.bind(1, stream_name(s));
  q.bind(2, static_cast<std::int64_t>(flight));
  if (sequenced) {
    q.bind(3, *std::min_element(c.ints[0].begin(), c.ints[0].end()));
    q.bind(4, *std::max_element(c.ints[0].begin(), c.ints[0].end()));
  } else {
    q.bind(3);
    q.bind(4);
  }
  q.bind(5, *std::min_element(stamps.begin(), stamps.end()));
  q.bind(6, *std::max_element(stamps.begin(), stamps.end()));
  q.bind(7, static_cast<std::int64_t>(c.samples));
  q.bind(8, blob.data(), static_cast<int>(blob.size()));
  q.exec();
  q.reset();
  c.clear();
}

}  // namespace

void RecordingWriter::write_chunk(Stream s, std::uint32_t flight, Pending& p) {
  const std::size_t n = p.columns.samples;
  if (n == 0) return;
  insert_chunk(*chunk_, s, flight, p.columns);
  dirty_ = true;
  switch (s) {
    case Stream::kImu: open_.imu += n; break;
    case Stream::kGroundTruth: open_.ground_truth += n; break;
    case Stream::kState: open_.state += n; break;
    case Stream::kMotorCommand: open_.motor_command += n; break;
  }
  if (s == Stream::kState) {
    auto last = last_state_.find(flight);
    if (last != last_state_.end() && last->second.second == 0) last->second.second = db_->getLastInsertRowid();
  }
}

void RecordingWriter::write_chunks(bool all) {
  const auto now = std::chrono::steady_clock::now();
  const auto hold = std::chrono::duration<double>(hold_s_);
  all = all || final_batch_;
  // A flight's streams are written together (a recorder killed loses the same
  // span of each), when one of them is due.
  std::unordered_set<std::uint32_t> due;
  for (const auto& [key, p] : pending_) {
    if (p.columns.samples == 0) continue;
    if (all || p.columns.samples >= kMinChunk || now - p.since >= hold || ended_.count(key.second)) {
      due.insert(key.second);
    }
  }
  for (auto it = pending_.begin(); it != pending_.end();) {
    const std::uint32_t flight = it->first.second;
    if (!due.count(flight)) {
      ++it;
      continue;
    }
    write_chunk(static_cast<Stream>(it->first.first), flight, it->second);
    // An ended flight's buffers go (samples that still come get new ones).
    it = all || ended_.count(flight) ? pending_.erase(it) : std::next(it);
  }
  final_batch_ = false;
}

// The final batch restates a flight's last state with its end phase: the
// chunk that holds that state is written again with it.
void RecordingWriter::mark_last_phase(std::uint32_t flight, std::int64_t rowid, int phase) {
  if (rowid == 0) {
    Pending& p = pending(Stream::kState, flight);
    if (p.columns.samples) p.columns.codes[0].back() = static_cast<std::uint8_t>(phase);
    return;
  }
  SQLite::Statement get(*db_, "SELECT data FROM chunks WHERE rowid = ?");
  get.bind(1, rowid);
  if (!get.executeStep()) return;
  const detail::Shape& sh = detail::shape(Stream::kState);
  chunk::Columns c;
  const SQLite::Column blob = get.getColumn(0);
  chunk::decode(blob.getBlob(), static_cast<std::size_t>(blob.getBytes()), sh.ints, sh.reals, sh.codes, c);
  get.reset();
  if (!c.samples) return;
  c.codes[0].back() = static_cast<std::uint8_t>(phase);
  const std::string data = chunk::encode(c, sh.exponents);
  SQLite::Statement put(*db_, "UPDATE chunks SET data = ?2 WHERE rowid = ?1");
  put.bind(1, rowid);
  put.bind(2, data.data(), static_cast<int>(data.size()));
  put.exec();
}

void RecordingWriter::add_compact(const rotorguard::RecordBatch& b) {
  for (const rotorguard::ImuSample& s : b.imu()) {
    Pending& p = pending(Stream::kImu, s.vehicle_id());
    chunk::Columns& c = p.columns;
    c.ints[0].push_back(i64(s.seq()));
    c.ints[1].push_back(i64(s.stamp_ns()));
    for (std::size_t k = 0; k < 3; ++k) c.reals[k].push_back(s.gyro()[k]);
    for (std::size_t k = 0; k < 3; ++k) c.reals[3 + k].push_back(s.specific_force()[k]);
    if (++c.samples >= kChunkSamples) write_chunk(Stream::kImu, s.vehicle_id(), p);
  }
  for (const rotorguard::GroundTruth& t : b.truth()) {
    Pending& p = pending(Stream::kGroundTruth, t.vehicle_id());
    chunk::Columns& c = p.columns;
    c.ints[0].push_back(i64(t.seq()));
    c.ints[1].push_back(i64(t.stamp_ns()));
    c.reals[0].push_back(t.severity());
    c.codes[0].push_back(static_cast<std::uint8_t>(t.condition()));
    c.codes[1].push_back(static_cast<std::uint8_t>(t.rotor()));
    for (std::size_t k = 0; k < 4; ++k) {
      c.reals[1 + k].push_back(t.rotor_effectiveness()[k]);
      c.codes[2 + k].push_back(static_cast<std::uint8_t>(t.rotor_conditions()[k]));
    }
    if (++c.samples >= kChunkSamples) write_chunk(Stream::kGroundTruth, t.vehicle_id(), p);
  }
  for (const rotorguard::VehicleState& s : b.states()) {
    auto last = last_state_.find(s.vehicle_id());
    if (b.last() && last != last_state_.end() && last->second.first == s.stamp_ns()) {
      mark_last_phase(s.vehicle_id(), last->second.second, static_cast<int>(s.phase()));
      continue;
    }
    Pending& p = pending(Stream::kState, s.vehicle_id());
    chunk::Columns& c = p.columns;
    c.ints[0].push_back(i64(s.stamp_ns()));
    std::size_t k = 0;
    for (double v : s.position()) c.reals[k++].push_back(v);
    for (double v : s.velocity()) c.reals[k++].push_back(v);
    for (double v : s.attitude()) c.reals[k++].push_back(v);
    for (double v : s.angular_velocity()) c.reals[k++].push_back(v);
    for (double v : s.rotor_speed()) c.reals[k++].push_back(v);
    c.reals[k++].push_back(s.battery_voltage());
    c.reals[k++].push_back(s.battery_current());
    for (double v : s.wind_velocity()) c.reals[k++].push_back(v);
    c.codes[0].push_back(static_cast<std::uint8_t>(s.phase()));
    ++c.samples;
    last_state_[s.vehicle_id()] = {s.stamp_ns(), 0};
    if (c.samples >= kChunkSamples) write_chunk(Stream::kState, s.vehicle_id(), p);
  }
  for (const rotorguard::MotorCommand& m : b.commands()) {
    Pending& p = pending(Stream::kMotorCommand, m.vehicle_id());
    chunk::Columns& c = p.columns;
    c.ints[0].push_back(i64(m.stamp_ns()));
    for (std::size_t k = 0; k < 4; ++k) c.reals[k].push_back(m.command()[k]);
    if (++c.samples >= kChunkSamples) write_chunk(Stream::kMotorCommand, m.vehicle_id(), p);
  }
  if (b.last()) final_batch_ = true;
  last_stamp_ns_ = std::max(last_stamp_ns_, b.stamp_ns());
}

void RecordingWriter::add(const rotorguard::FlightInfo& f) {
  dirty_ = true;
  ensure_flight(f.vehicle_id());
  SQLite::Statement& q = *flight_info_;
  q.bind(1, static_cast<std::int64_t>(f.vehicle_id()));
  q.bind(2, static_cast<std::int64_t>(f.plant_id()));
  q.bind(3, i64(f.seed()));
  q.bind(4, f.model());
  q.bind(5, f.mass());
  q.bind(6, f.payload());
  q.bind(7, f.wind_speed());
  q.bind(8, f.wind_direction());
  q.bind(9, f.turbulence_w20());
  q.bind(10, static_cast<std::int64_t>(f.gusts()));
  for (int i = 0; i < 3; ++i) q.bind(11 + i, f.start_position()[i]);
  q.bind(14, f.duration());
  q.bind(15, f.control_rate());
  q.bind(16, f.imu_rate());
  q.bind(17, f.tag());
  q.exec();
  q.reset();
  if (!f.vehicle().empty()) set_meta("flight " + std::to_string(f.vehicle_id()) + " vehicle", f.vehicle());
}

void RecordingWriter::add(const rotorguard::Detection& d) {
  dirty_ = true;
  ++open_.detections;
  ensure_flight(d.vehicle_id());
  SQLite::Statement& q = *detection_;
  const auto name = [](rotorguard::FaultCondition c, int rotor) {
    return dynamics::label_name(static_cast<dynamics::FaultCondition>(c), rotor);
  };
  q.bind(1, static_cast<std::int64_t>(d.vehicle_id()));
  q.bind(2, i64(d.seq()));
  q.bind(3, i64(d.stamp_ns()));
  q.bind(4, name(d.condition(), d.rotor()));
  q.bind(5, static_cast<double>(d.margin()));
  q.bind(6, d.state() == rotorguard::DETECTION_WARMING_UP ? "warming_up"
            : d.state() == rotorguard::DETECTION_ALARM   ? "alarm"
            : d.state() == rotorguard::DETECTION_GROUNDED ? "grounded"
                                                         : "nominal");
  if (d.state() == rotorguard::DETECTION_ALARM) {
    q.bind(7, name(d.alarm_condition(), d.alarm_rotor()));
  } else {
    q.bind(7);
  }
  q.bind(8, i64(d.latency_ns()));
  // float32 little-endian, in the model's class order (`classes` of them).
  q.bind(9, d.probabilities().data(), static_cast<int>(std::min<std::size_t>(d.classes(), 21) * sizeof(float)));
  // Each rotor's condition and remaining effectiveness (NULL where unknown).
  for (std::size_t r = 0; r < 4; ++r) {
    if (const char* c = condition_text(static_cast<int>(d.rotor_conditions()[r]))) q.bind(10 + int(r), c);
    else q.bind(10 + int(r));
    const float e = d.rotor_effectiveness()[r];
    if (std::isfinite(e)) q.bind(14 + int(r), static_cast<double>(e));
    else q.bind(14 + int(r));
  }
  q.exec();
  q.reset();
}

void RecordingWriter::add(const rotorguard::VehicleEvent& e) {
  dirty_ = true;
  ensure_flight(e.vehicle_id());
  SQLite::Statement& q = *event_;
  q.bind(1, static_cast<std::int64_t>(e.vehicle_id()));
  q.bind(2, i64(e.stamp_ns()));
  q.bind(3, event_name(e.kind()));
  q.bind(4, e.impact_speed());
  q.bind(5, e.detail());
  q.exec();
  q.reset();
  const bool crashed = e.kind() == rotorguard::EVENT_CRASHED, failed = e.kind() == rotorguard::EVENT_SIM_FAILED;
  if (crashed || failed || e.kind() == rotorguard::EVENT_FINISHED) {
    ended_.insert(e.vehicle_id());
    SQLite::Statement& o = *flight_outcome_;
    o.bind(1, static_cast<std::int64_t>(e.vehicle_id()));
    o.bind(2, crashed ? "crashed" : failed ? "sim_failed" : "finished");
    o.bind(3, ns_to_s(e.stamp_ns()));
    o.bind(4, e.impact_speed());
    o.bind(5, e.detail());
    o.exec();
    o.reset();
  }
}

void RecordingWriter::add_log_event(std::uint32_t flight, std::uint64_t stamp_ns, const std::string& kind,
                                    const std::string& detail) {
  dirty_ = true;
  ensure_flight(flight);
  SQLite::Statement& q = *log_event_;
  q.bind(1, static_cast<std::int64_t>(flight));
  q.bind(2, i64(stamp_ns));
  q.bind(3, kind);
  q.bind(4, detail);
  q.exec();
  q.reset();
}

void RecordingWriter::add(const rotorguard::FaultCommand& f) {
  dirty_ = true;
  ensure_flight(f.vehicle_id());
  SQLite::Statement& q = *fault_;
  q.bind(1, static_cast<std::int64_t>(f.vehicle_id()));
  q.bind(2, static_cast<std::int64_t>(f.event_id()));
  q.bind(3, condition(f.condition()));
  q.bind(4, static_cast<int>(f.rotor()));
  q.bind(5, f.severity());
  q.bind(6, ns_to_s(f.onset_ns()));
  q.bind(7, ns_to_s(f.duration_ns()));
  q.bind(8, f.ramp_s());
  q.bind(9, f.vibration_force());
  q.bind(10, f.dropout_mean_s());
  q.bind(11, i64(f.seed()));
  q.exec();
  q.reset();
  flight_label_->bind(1, static_cast<std::int64_t>(f.vehicle_id()));
  flight_label_->exec();
  flight_label_->reset();
}

void RecordingWriter::add(const rotorguard::GainCommand& g) {
  dirty_ = true;
  ensure_flight(g.vehicle_id());
  SQLite::Statement& q = *gain_;
  q.bind(1, static_cast<std::int64_t>(g.vehicle_id()));
  q.bind(2, static_cast<std::int64_t>(g.event_id()));
  q.bind(3, ns_to_s(g.at_ns()));
  q.bind(4, g.name());
  q.bind(5, g.gains_yaml());
  q.exec();
  q.reset();
  flight_gains_->bind(1, static_cast<std::int64_t>(g.vehicle_id()));
  flight_gains_->exec();
  flight_gains_->reset();
}

void RecordingWriter::add(const rotorguard::WindCommand& w) {
  dirty_ = true;
  ensure_flight(w.vehicle_id());
  nlohmann::json gusts = nlohmann::json::array();
  for (const rotorguard::Gust& g : w.gusts()) {
    gusts.push_back({{"onset", g.onset()}, {"duration", g.duration()}, {"amplitude", g.amplitude()},
                     {"direction", g.direction()}, {"down", g.down()}});
  }
  SQLite::Statement& q = *wind_;
  q.bind(1, static_cast<std::int64_t>(w.vehicle_id()));
  q.bind(2, static_cast<std::int64_t>(w.event_id()));
  q.bind(3, ns_to_s(w.at_ns()));
  q.bind(4, w.speed());
  q.bind(5, w.direction());
  q.bind(6, w.turbulence_w20());
  q.bind(7, gusts.dump());
  q.exec();
  q.reset();
}

void RecordingWriter::add(const rotorguard::ScenarioManifest& m) {
  dirty_ = true;
  SQLite::Statement& q = *scenario_;
  q.bind(1, static_cast<std::int64_t>(m.injector_id()));
  q.bind(2, m.name());
  q.bind(3, i64(m.seed()));
  q.bind(4, static_cast<std::int64_t>(m.fault_events()));
  q.bind(5, static_cast<std::int64_t>(m.gain_events()));
  q.bind(6, static_cast<std::int64_t>(m.wind_events()));
  q.exec();
  q.reset();
  flight_scenario_->bind(1, m.name());
  flight_scenario_->exec();
  flight_scenario_->reset();
}

void RecordingWriter::add_gap(std::uint32_t flight, std::uint64_t from_seq, std::uint64_t to_seq,
                              std::uint64_t after_stamp_ns, std::uint64_t before_stamp_ns, const std::string& reason) {
  SQLite::Statement& g = *gap_;
  g.bind(1, static_cast<std::int64_t>(flight));
  g.bind(2, i64(from_seq));
  g.bind(3, static_cast<std::int64_t>(to_seq));
  g.bind(4, i64(after_stamp_ns));
  g.bind(5, i64(before_stamp_ns));
  g.bind(6, reason);
  g.bind(7, now_utc());
  g.exec();
  g.reset();
  dirty_ = true;
}

void RecordingWriter::set_meta(const std::string& key, const std::string& value) {
  if (!tx_) throw std::logic_error(path_ + ": set_meta() after close() or abandon()");
  SQLite::Statement s(*db_, "INSERT OR REPLACE INTO meta VALUES(?, ?)");
  s.bind(1, key);
  s.bind(2, value);
  s.exec();
  dirty_ = true;
}

void RecordingWriter::commit() {
  if (!tx_) return;  // closed or abandoned
  // The chunks due (every one at close()) make the transaction dirty.
  if (encoding_ == Encoding::kCompact) write_chunks(closed_);
  if (!dirty_) return;  // nothing since the last commit: no empty transaction, no fsync
  SQLite::Statement& c = *commit_;
  c.bind(1, now_utc());
  c.bind(2, i64(open_.imu));
  c.bind(3, i64(open_.ground_truth));
  c.bind(4, i64(open_.state));
  c.bind(5, i64(open_.motor_command));
  c.bind(6, i64(last_stamp_ns_));
  c.exec();
  c.reset();
  tx_->commit();
  dirty_ = false;
  ++commits_;
  total_.imu += open_.imu;
  total_.ground_truth += open_.ground_truth;
  total_.state += open_.state;
  total_.motor_command += open_.motor_command;
  total_.detections += open_.detections;
  open_ = {};
  tx_ = std::make_unique<SQLite::Transaction>(*db_);
}

void RecordingWriter::close() {
  if (closed_) return;
  closed_ = true;  // whatever happens below, never again (the destructor calls close())
  commit();
  tx_.reset();  // the empty transaction just opened rolls back
  {
    SQLite::Transaction tx(*db_);
    // Flights of a scenario that arrived after their rows: name them now.
    db_->exec("UPDATE flights SET scenario=(SELECT name FROM scenarios ORDER BY injector_id LIMIT 1) "
              "WHERE scenario IS NULL AND EXISTS(SELECT 1 FROM scenarios)");
    db_->exec(kIndices);
    if (encoding_ == Encoding::kRows) db_->exec(kRowIndices);
    db_->exec("UPDATE meta SET value='1' WHERE key='complete'");
    tx.commit();
  }
  // A finished recording is one self-contained file, so that readers leave no
  // -wal or -shm beside it. Best effort: a reader holding the file open keeps it
  // in WAL mode, which is as valid.
  try {
    db_->exec("PRAGMA journal_mode=DELETE");
  } catch (const SQLite::Exception&) {
  }
}

void RecordingWriter::abandon() noexcept {
  closed_ = true;
  try {
    tx_.reset();  // an uncommitted SQLite::Transaction rolls back when destroyed
  } catch (...) {
  }
}

namespace {

// Every row of `src`'s tables into `db`'s, by column name (a column the source
// lacks is NULL: an older recording); a table the source lacks is skipped.
void copy_tables(SQLite::Database& db, const std::vector<std::string>& tables) {
  const auto columns = [&](const std::string& schema, const std::string& table) {
    std::vector<std::string> c;
    SQLite::Statement q(db, "SELECT name FROM pragma_table_info(?, ?)");
    q.bind(1, table);
    q.bind(2, schema);
    while (q.executeStep()) c.push_back(q.getColumn(0).getString());
    return c;
  };
  for (const std::string& t : tables) {
    const std::vector<std::string> have = columns("src", t);
    if (have.empty()) continue;  // an older recording without that table, or the other encoding's
    std::string names, values;
    for (const std::string& c : columns("main", t)) {
      names += (names.empty() ? "" : ", ") + c;
      values += (values.empty() ? "" : ", ") +
                (std::find(have.begin(), have.end(), c) != have.end() ? c : std::string("NULL"));
    }
    db.exec("INSERT INTO main." + t + " (" + names + ") SELECT " + values + " FROM src." + t);
  }
}

const std::vector<std::string> kEventTables = {"flights", "events",    "faults", "gain_switches", "wind_changes",
                                               "scenarios", "gaps", "detections", "commits"};

void attach(SQLite::Database& db, const std::string& path) {
  SQLite::Statement q(db, "ATTACH DATABASE ? AS src");
  q.bind(1, path);
  q.exec();
}

void remove_recording(const std::string& path) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix, ec);
}

}  // namespace

std::size_t merge_recordings(const std::string& out, const std::vector<std::string>& inputs) {
  if (std::filesystem::exists(out)) throw std::runtime_error(out + ": exists; a recording is never overwritten");
  if (inputs.empty()) throw std::runtime_error("nothing to merge");
  // Each one a recording, and no flight in two: refused before `out` exists.
  std::map<std::int64_t, std::string> owner;  // flight: the input it is in
  std::optional<Encoding> encoding;
  for (const std::string& in : inputs) {
    const auto db = open_recording(in);
    const Encoding e = encoding_of(*db);
    if (encoding && *encoding != e) {
      throw std::runtime_error(in + " is in the " + encoding_name(e) + " encoding, " + inputs.front() + " in the " +
                               encoding_name(*encoding) + " one: shards of one campaign are in one encoding");
    }
    encoding = e;
    SQLite::Statement q(*db, "SELECT flight FROM flights");
    while (q.executeStep()) {
      const std::int64_t f = q.getColumn(0).getInt64();
      const auto [it, fresh] = owner.emplace(f, in);
      if (!fresh) throw std::runtime_error("flight " + std::to_string(f) + " is in " + it->second + " and " + in);
    }
  }
  std::string from;
  for (const std::string& in : inputs) from += (from.empty() ? "" : ", ") + in;
  {
    RecordingWriter w(out, "rotorguard-campaign --merge", false, *encoding);
    w.set_meta("merged_from", from);
    w.close();
  }
  try {
    SQLite::Database db(out, SQLite::OPEN_READWRITE);
    std::vector<std::string> tables = kEventTables;
    tables.erase(std::remove(tables.begin(), tables.end(), "commits"), tables.end());
    for (const char* t : {"imu", "ground_truth", "state", "motor_command", "chunks"}) tables.emplace_back(t);
    for (const std::string& in : inputs) {
      attach(db, in);
      {
        SQLite::Transaction tx(db);  // one input at a time (an attached file detaches outside a transaction)
        copy_tables(db, tables);
        db.exec("INSERT OR REPLACE INTO main.meta SELECT key, value FROM src.meta WHERE key LIKE 'flight % %'");
        tx.commit();
      }
      db.exec("DETACH DATABASE src");
    }
  } catch (const std::exception& e) {
    remove_recording(out);
    throw std::runtime_error(std::string("merging into ") + out + ": " + e.what());
  }
  const std::size_t flights = owner.size();
  return flights;
}

ConvertStats convert_recording(const std::string& in, const std::string& out, Encoding encoding) {
  if (std::filesystem::exists(out)) throw std::runtime_error(out + ": exists; a recording is never overwritten");
  ConvertStats stats;
  const auto src = open_recording(in);
  stats.from = encoding_of(*src);
  {
    RecordingWriter w(out, "rotorguard-campaign --convert", false, encoding);
    w.close();
  }
  try {
    SQLite::Database db(out, SQLite::OPEN_READWRITE);
    db.exec("PRAGMA journal_mode=WAL");
    attach(db, in);
    SQLite::Transaction tx(db);
    db.exec("DELETE FROM main.meta WHERE key NOT IN ('format', 'encoding')");
    db.exec("INSERT OR IGNORE INTO main.meta SELECT key, value FROM src.meta");
    db.exec("DELETE FROM main.commits");  // the source's history instead of the empty file's one commit
    copy_tables(db, kEventTables);
    SQLite::Statement m(db, "INSERT OR REPLACE INTO main.meta VALUES('converted_from', ?)");
    m.bind(1, in + " (" + encoding_name(stats.from) + ")");
    m.exec();
    // The streams, flight by flight, read in the source's encoding and
    // written in the target's.
    const bool compact = encoding == Encoding::kCompact;
    std::unique_ptr<SQLite::Statement> chunk_row;
    if (compact) chunk_row = std::make_unique<SQLite::Statement>(db, "INSERT INTO main.chunks VALUES(?,?,?,?,?,?,?,?)");
    const auto shaped = [](Stream s) {
      const detail::Shape& sh = detail::shape(s);
      return chunk::Columns(sh.ints, sh.reals, sh.codes);
    };
    {
      chunk::Columns c = shaped(Stream::kImu);
      std::optional<SQLite::Statement> row;
      if (!compact) row.emplace(db, "INSERT INTO main.imu VALUES(?,?,?,?,?,?,?,?,?)");
      scan_imu_only(*src, [&](std::uint32_t flight, const std::vector<ImuRow>& rows) {
        for (const ImuRow& r : rows) {
          ++stats.imu;
          if (compact) {
            c.ints[0].push_back(i64(r.seq));
            c.ints[1].push_back(i64(r.stamp_ns));
            for (std::size_t k = 0; k < 6; ++k) c.reals[k].push_back(r.v[k]);
            if (++c.samples >= RecordingWriter::kChunkSamples) insert_chunk(*chunk_row, Stream::kImu, flight, c);
            continue;
          }
          row->bind(1, static_cast<std::int64_t>(flight));
          row->bind(2, i64(r.seq));
          row->bind(3, i64(r.stamp_ns));
          for (int k = 0; k < 6; ++k) row->bind(4 + k, r.v[std::size_t(k)]);
          row->exec();
          row->reset();
        }
        if (compact) insert_chunk(*chunk_row, Stream::kImu, flight, c);
      });
    }
    {
      chunk::Columns c = shaped(Stream::kGroundTruth);
      std::optional<SQLite::Statement> row;
      if (!compact) row.emplace(db, "INSERT INTO main.ground_truth VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
      scan_truth(*src, [&](std::uint32_t flight, const std::vector<TruthRow>& rows) {
        for (const TruthRow& r : rows) {
          if (compact) {
            c.ints[0].push_back(i64(r.seq));
            c.ints[1].push_back(i64(r.stamp_ns));
            c.reals[0].push_back(r.severity);
            c.codes[0].push_back(static_cast<std::uint8_t>(r.condition));
            c.codes[1].push_back(static_cast<std::uint8_t>(r.rotor));
            for (std::size_t k = 0; k < 4; ++k) {
              c.reals[1 + k].push_back(r.effectiveness[k]);
              c.codes[2 + k].push_back(static_cast<std::uint8_t>(r.conditions[k]));
            }
            if (++c.samples >= RecordingWriter::kChunkSamples) insert_chunk(*chunk_row, Stream::kGroundTruth, flight, c);
            continue;
          }
          row->bind(1, static_cast<std::int64_t>(flight));
          row->bind(2, i64(r.seq));
          row->bind(3, i64(r.stamp_ns));
          if (const char* name = condition_text(r.condition)) {
            row->bind(4, name);
          } else {
            row->bind(4);  // unknown in the source: NULL, as a reader of either encoding refuses it
          }
          row->bind(5, r.rotor);
          row->bind(6, r.severity);
          for (std::size_t k = 0; k < 4; ++k) {
            if (const char* name = condition_text(r.conditions[k])) {
              row->bind(7 + int(k), name);
            } else {
              row->bind(7 + int(k));
            }
            row->bind(11 + int(k), r.effectiveness[k]);
          }
          row->exec();
          row->reset();
        }
        if (compact) insert_chunk(*chunk_row, Stream::kGroundTruth, flight, c);
      });
    }
    {
      chunk::Columns c = shaped(Stream::kState);
      std::string cols = "flight, stamp_ns", marks = "?,?";
      for (const char* name : kStateColumns) cols += std::string(", ") + name, marks += ",?";
      std::optional<SQLite::Statement> row;
      if (!compact) row.emplace(db, "INSERT INTO main.state(" + cols + ", phase) VALUES(" + marks + ",?)");
      scan_states(*src, [&](std::uint32_t flight, const std::vector<StateRow>& rows) {
        for (const StateRow& r : rows) {
          if (compact) {
            c.ints[0].push_back(i64(r.stamp_ns));
            for (std::size_t k = 0; k < 22; ++k) c.reals[k].push_back(r.v[k]);
            c.codes[0].push_back(static_cast<std::uint8_t>(r.phase));
            if (++c.samples >= RecordingWriter::kChunkSamples) insert_chunk(*chunk_row, Stream::kState, flight, c);
            continue;
          }
          row->bind(1, static_cast<std::int64_t>(flight));
          row->bind(2, i64(r.stamp_ns));
          for (int k = 0; k < 22; ++k) row->bind(3 + k, r.v[std::size_t(k)]);
          row->bind(25, phase_name(r.phase));
          row->exec();
          row->reset();
        }
        if (compact) insert_chunk(*chunk_row, Stream::kState, flight, c);
      });
    }
    {
      chunk::Columns c = shaped(Stream::kMotorCommand);
      std::optional<SQLite::Statement> row;
      if (!compact) row.emplace(db, "INSERT INTO main.motor_command VALUES(?,?,?,?,?,?)");
      scan_commands(*src, [&](std::uint32_t flight, const std::vector<CommandRow>& rows) {
        for (const CommandRow& r : rows) {
          if (compact) {
            c.ints[0].push_back(i64(r.stamp_ns));
            for (std::size_t k = 0; k < 4; ++k) c.reals[k].push_back(r.u[k]);
            if (++c.samples >= RecordingWriter::kChunkSamples) insert_chunk(*chunk_row, Stream::kMotorCommand, flight, c);
            continue;
          }
          row->bind(1, static_cast<std::int64_t>(flight));
          row->bind(2, i64(r.stamp_ns));
          for (int k = 0; k < 4; ++k) row->bind(3 + k, r.u[std::size_t(k)]);
          row->exec();
          row->reset();
        }
        if (compact) insert_chunk(*chunk_row, Stream::kMotorCommand, flight, c);
      });
    }
    if (!compact) db.exec(kRowIndices);
    tx.commit();
    db.exec("DETACH DATABASE src");
    db.exec("PRAGMA journal_mode=DELETE");
  } catch (const std::exception& e) {
    remove_recording(out);
    throw std::runtime_error(std::string("converting ") + in + " into " + out + ": " + e.what());
  }
  stats.flights = flight_ids(*open_recording(out)).size();
  return stats;
}

std::unique_ptr<SQLite::Database> open_recording(const std::string& path) {
  if (!std::filesystem::exists(path)) throw std::runtime_error(path + ": no such recording");
  std::unique_ptr<SQLite::Database> db;
  try {
    db = std::make_unique<SQLite::Database>(path, SQLite::OPEN_READONLY);
    SQLite::Statement q(*db, "SELECT value FROM meta WHERE key='format'");
    if (!q.executeStep()) throw std::runtime_error("no format entry in its meta table");
    const int format = std::stoi(q.getColumn(0).getString());
    if (format > kFormatVersion) {
      throw std::runtime_error("format " + std::to_string(format) + " is newer than this build reads (" +
                               std::to_string(kFormatVersion) + ")");
    }
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": not a rotorguard recording (" + e.what() + ")");
  }
  return db;
}

std::vector<std::uint32_t> flight_ids(SQLite::Database& db) {
  std::vector<std::uint32_t> out;
  SQLite::Statement q(db, "SELECT flight FROM flights ORDER BY flight");
  while (q.executeStep()) out.push_back(static_cast<std::uint32_t>(q.getColumn(0).getInt64()));
  return out;
}

FlightData read_flight(SQLite::Database& db, std::uint32_t flight) {
  FlightData d;
  d.flight = flight;
  {
    SQLite::Statement q(db, "SELECT mass, imu_rate FROM flights WHERE flight = ?");
    q.bind(1, static_cast<std::int64_t>(flight));
    if (!q.executeStep()) {
      throw std::runtime_error(db.getFilename() + ": no flight " + std::to_string(flight));
    }
    d.mass = q.getColumn(0).isNull() ? 0.0 : q.getColumn(0).getDouble();
    d.imu_rate = q.getColumn(1).isNull() ? 0.0 : q.getColumn(1).getDouble();
  }
  {
    SQLite::Statement q(db, "SELECT value FROM meta WHERE key = ?");
    q.bind(1, "flight " + std::to_string(flight) + " vehicle");
    if (q.executeStep()) d.vehicle = q.getColumn(0).getString();
  }
  for (const ImuRow& r : read_imu(db, flight)) {
    d.imu_ns.push_back(r.stamp_ns);
    d.imu.push_back(r.v);
  }
  for (const CommandRow& r : read_commands(db, flight)) {
    d.command_ns.push_back(r.stamp_ns);
    d.commands.push_back(r.u);
  }
  {
    SQLite::Statement q(db, "SELECT stamp_ns, kind FROM events WHERE flight = ? ORDER BY stamp_ns, rowid");
    q.bind(1, static_cast<std::int64_t>(flight));
    while (q.executeStep()) {
      d.events.emplace_back(static_cast<std::uint64_t>(q.getColumn(0).getInt64()), q.getColumn(1).getString());
    }
  }
  return d;
}

}  // namespace rotorguard::recording
