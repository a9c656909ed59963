// The export loop: one ordered cursor per table, merged in step with the IMU rows.
#include "export/exporter.hpp"

#include <SQLiteCpp/SQLiteCpp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>

#include "dynamics/rotor_fault.hpp"
#include "export/detail.hpp"
#include "recording/queries.hpp"
#include "recording/recording.hpp"

namespace rotorguard::exporter {
namespace {

using detail::Source;
namespace d = detail;

constexpr double kNull = std::numeric_limits<double>::quiet_NaN();

double real(const SQLite::Column& c) { return c.isNull() ? kNull : c.getDouble(); }

struct StateRow {
  std::int64_t stamp_ns = 0;
  double v[d::kStateValues];
  std::string phase;
  bool has_phase = false;
};

struct CommandRow {
  std::int64_t stamp_ns = 0;
  double u[4];
};

struct WindRow {
  double speed, direction, turbulence;
};

struct GainRow {
  std::string name;
  bool has_name = false;
};

struct FlightRow {
  double payload = kNull, wind_speed = kNull, wind_direction = kNull, turbulence = kNull;
  std::string outcome;
  bool has_outcome = false;
};

// The roll, pitch, yaw (ZYX), body velocity, speed and altitude of a state.
void derive(StateRow& s) {
  double* v = s.v;
  const double n = std::sqrt(v[d::kQw] * v[d::kQw] + v[d::kQx] * v[d::kQx] + v[d::kQy] * v[d::kQy] +
                             v[d::kQz] * v[d::kQz]);
  if (std::isfinite(n) && n > 0) {
    const double w = v[d::kQw] / n, x = v[d::kQx] / n, y = v[d::kQy] / n, z = v[d::kQz] / n;
    // R (body FRD -> world NED) = Rz(psi) Ry(theta) Rx(phi).
    const double r[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                            {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                            {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
    v[d::kPhi] = std::atan2(r[2][1], r[2][2]);
    v[d::kTheta] = std::asin(std::clamp(-r[2][0], -1.0, 1.0));
    v[d::kPsi] = std::atan2(r[1][0], r[0][0]);
    for (int i = 0; i < 3; ++i) {  // R^T v_NED
      v[d::kBodyU + i] = r[0][i] * v[d::kVelN] + r[1][i] * v[d::kVelE] + r[2][i] * v[d::kVelD];
    }
  } else {
    for (int i = d::kPhi; i <= d::kBodyW; ++i) v[i] = kNull;
  }
  v[d::kSpeed] = std::sqrt(v[d::kVelN] * v[d::kVelN] + v[d::kVelE] * v[d::kVelE] + v[d::kVelD] * v[d::kVelD]);
  v[d::kAltitude] = -v[d::kPosD] + 0.0;  // + 0.0: on the ground it is 0, not -0
}

void load_state(SQLite::Statement& q, StateRow& s) {
  s.stamp_ns = q.getColumn(1).getInt64();
  for (int i = 0; i < d::kRecordedStateValues; ++i) s.v[i] = real(q.getColumn(2 + i));
  const SQLite::Column phase = q.getColumn(2 + d::kRecordedStateValues);
  s.has_phase = !phase.isNull();
  if (s.has_phase) s.phase = phase.getString();
  derive(s);
}

void load_command(SQLite::Statement& q, CommandRow& c) {
  c.stamp_ns = q.getColumn(1).getInt64();
  for (int i = 0; i < 4; ++i) c.u[i] = real(q.getColumn(2 + i));
}

void load_wind(SQLite::Statement& q, WindRow& w) {
  w = {real(q.getColumn(2)), real(q.getColumn(3)), real(q.getColumn(4))};
}

void load_gain(SQLite::Statement& q, GainRow& g) {
  const SQLite::Column name = q.getColumn(2);
  g.has_name = !name.isNull();
  if (g.has_name) g.name = name.getString();
}

// Rows of a query ordered by (flight, key) (its first two columns, integers):
// advance(flight, key) returns the last row of `flight` with a key <= `key`, or
// null. Calls come in (flight, key) order (IMU stamps grow with seq), so the
// cursor only moves on and holds one row.
template <class R>
class Latest {
 public:
  using Load = void (*)(SQLite::Statement&, R&);
  Latest(SQLite::Statement q, Load load) : q_(std::move(q)), load_(load) {
    has_next_ = q_.executeStep();
  }
  const R* advance(std::int64_t flight, std::int64_t key) {
    if (flight != flight_) {
      flight_ = flight;
      valid_ = false;
    }
    while (has_next_) {
      const std::int64_t f = q_.getColumn(0).getInt64();
      if (f > flight || (f == flight && q_.getColumn(1).getInt64() > key)) break;
      if (f == flight) {
        load_(q_, row_);
        valid_ = true;
      }
      has_next_ = q_.executeStep();
    }
    return valid_ ? &row_ : nullptr;
  }

 private:
  SQLite::Statement q_;
  Load load_;
  bool has_next_ = false, valid_ = false;
  std::int64_t flight_ = std::numeric_limits<std::int64_t>::min();
  R row_{};
};

// One joined row: the IMU sample, its label and what was in force at its stamp.
struct Row {
  std::int64_t flight = 0, seq = 0, stamp_ns = 0;
  double time = 0;
  double imu[6];
  bool has_truth = false;
  const char* condition = nullptr;  // canonical name; null without a ground_truth row
  double rotor = kNull, severity = kNull;
  const std::string* label = nullptr;
  const FlightRow* info = nullptr;
  double wind_speed = kNull, wind_direction = kNull, turbulence = kNull;
  const StateRow* state = nullptr;
  const CommandRow* command = nullptr;
  const GainRow* gains = nullptr;
};

// A value of a row as the writers take it.
struct Value {
  enum class Kind : std::uint8_t { kMissing, kReal, kInteger, kText } kind = Kind::kMissing;
  double real = 0;
  std::int64_t integer = 0;
  std::string_view text;
};

Value number(double v) {
  Value out;
  if (std::isfinite(v)) {
    out.kind = Value::Kind::kReal;
    out.real = v;
  }
  return out;
}
Value integer(std::int64_t v) {
  Value out;
  out.kind = Value::Kind::kInteger;
  out.integer = v;
  return out;
}
Value text(std::string_view s) {
  Value out;
  out.kind = Value::Kind::kText;
  out.text = s;
  return out;
}

Value get(const Row& r, const d::ColumnDef& c) {
  switch (c.source) {
    case Source::kFlight: return integer(r.flight);
    case Source::kSeq: return integer(r.seq);
    case Source::kStampNs: return integer(r.stamp_ns);
    case Source::kTime: return number(r.time);
    case Source::kImu: return number(r.imu[c.index]);
    case Source::kState: return r.state ? number(r.state->v[c.index]) : Value{};
    case Source::kStateStamp: return r.state ? integer(r.state->stamp_ns) : Value{};
    case Source::kPhase: return r.state && r.state->has_phase ? text(r.state->phase) : Value{};
    case Source::kCommand: return r.command ? number(r.command->u[c.index]) : Value{};
    case Source::kCommandStamp: return r.command ? integer(r.command->stamp_ns) : Value{};
    case Source::kCondition: return r.condition ? text(r.condition) : Value{};
    case Source::kRotor: return std::isfinite(r.rotor) ? integer(static_cast<std::int64_t>(r.rotor)) : Value{};
    case Source::kSeverity: return number(r.severity);
    case Source::kLabel: return r.label ? text(*r.label) : Value{};
    case Source::kWindSpeed: return number(r.wind_speed);
    case Source::kWindDirection: return number(r.wind_direction);
    case Source::kTurbulence: return number(r.turbulence);
    case Source::kPayload: return r.info ? number(r.info->payload) : Value{};
    case Source::kGains: return r.gains && r.gains->has_name ? text(r.gains->name) : Value{};
    case Source::kOutcome: return r.info && r.info->has_outcome ? text(r.info->outcome) : Value{};
  }
  return {};
}

// Formats rows as CSV or ARFF into an OutputFile.
class Writer {
 public:
  Writer(Format format, Schema schema, std::vector<d::ColumnDef> columns, std::string note)
      : format_(format), schema_(schema), columns_(std::move(columns)), note_(std::move(note)) {}

  void header(std::string& out, const std::string& source) const {
    if (format_ == Format::kCsv) {
      for (std::size_t i = 0; i < columns_.size(); ++i) {
        if (i) out.push_back(',');
        d::append_csv_field(out, columns_[i].column.name);
      }
      out.append("\r\n");
      return;
    }
    std::string name = std::filesystem::path(source).filename().string();
    for (char& ch : name) ch = (ch == '\n' || ch == '\r') ? ' ' : ch;
    out += "% rotorguard-export --schema " + std::string(schema_name(schema_)) + " of " + name + "\n";
    out += "% One instance per IMU sample, ordered by flight then seq. SI units, angles in radians;\n";
    out += "% world frame NED, body frame FRD. ? = missing (e.g. no state yet). rotorguard-export --help\n";
    out += "% describes every attribute.\n";
    if (!note_.empty()) out += note_;
    out += "@relation ";
    d::append_arff_quoted(out, std::string("rotorguard-") + schema_name(schema_));
    out += "\n\n";
    for (const d::ColumnDef& c : columns_) {
      out += "@attribute ";
      d::append_arff_quoted(out, c.column.name);
      switch (c.column.type) {
        case ColumnType::kNumeric: out += " numeric"; break;
        case ColumnType::kString: out += " string"; break;
        case ColumnType::kNominal:
          out += " {";
          for (std::size_t i = 0; i < c.column.values.size(); ++i) {
            if (i) out.push_back(',');
            d::append_arff_quoted(out, c.column.values[i]);
          }
          out += "}";
          break;
      }
      out += "\n";
    }
    out += "\n@data\n";
  }

  void row(std::string& out, const Row& r) const {
    const bool csv = format_ == Format::kCsv;
    for (std::size_t i = 0; i < columns_.size(); ++i) {
      if (i) out.push_back(',');
      const Value v = get(r, columns_[i]);
      switch (v.kind) {
        case Value::Kind::kMissing:
          if (!csv) out.push_back('?');
          break;
        case Value::Kind::kReal: d::append_number(out, v.real); break;
        case Value::Kind::kInteger: d::append_integer(out, v.integer); break;
        case Value::Kind::kText:
          if (csv) {
            d::append_csv_field(out, v.text);
          } else {
            check_nominal(columns_[i].column, v.text, r);
            d::append_arff_quoted(out, v.text);
          }
          break;
      }
    }
    out.append(csv ? "\r\n" : "\n");
  }

 private:
  static void check_nominal(const Column& c, std::string_view v, const Row& r) {
    if (c.type != ColumnType::kNominal) return;
    if (std::find(c.values.begin(), c.values.end(), v) != c.values.end()) return;
    throw std::runtime_error("flight " + std::to_string(r.flight) + " seq " + std::to_string(r.seq) + ": " + c.name +
                             " '" + std::string(v) + "' is none of the values ARFF declares for it");
  }

  Format format_;
  Schema schema_;
  std::vector<d::ColumnDef> columns_;
  std::string note_;  // "% ..." lines after the header's own: decimation, columns left out
};

// The labels by (condition, rotor), and the condition names, built once.
class Labels {
 public:
  Labels() {
    labels_[0][0] = dynamics::label_name(dynamics::FaultCondition::kHover, 0);
    for (int c = 1; c < kConditions; ++c) {
      for (int rotor = 1; rotor <= 4; ++rotor) {
        labels_[c][rotor] = dynamics::label_name(static_cast<dynamics::FaultCondition>(c), rotor);
      }
    }
  }
  // Sets r's condition and label from a ground_truth row; throws on a condition
  // or rotor no label has.
  void apply(Row& r, const std::string& condition, double rotor) const {
    const auto c = dynamics::parse_condition(condition);
    if (!c) fail(r, "condition '" + condition + "' is not a fault condition (hover, stabilize, abrupt, destabilize, loss_signal, failure)");
    const int ci = static_cast<int>(*c);
    r.condition = dynamics::condition_name(*c);
    if (ci == 0) {
      r.label = &labels_[0][0];
      return;
    }
    if (!(rotor >= 1 && rotor <= 4)) fail(r, "condition " + condition + " on rotor " + format_number(rotor) +
                                                 " (rotors are 1..4)");
    r.label = &labels_[ci][static_cast<int>(rotor)];
  }

 private:
  [[noreturn]] static void fail(const Row& r, const std::string& what) {
    throw std::runtime_error("ground_truth of flight " + std::to_string(r.flight) + " seq " + std::to_string(r.seq) +
                             ": " + what);
  }
  static constexpr int kConditions = 6;
  std::string labels_[kConditions][5];
};

// The flights' rows, as the export carries them (NULL: kNull).
std::map<std::int64_t, FlightRow> load_flights(SQLite::Database& db) {
  std::map<std::int64_t, FlightRow> flights;
  for (const auto& [id, facts] : recording::queries::flight_facts(db)) {
    FlightRow& f = flights[id];
    f.payload = facts.payload.value_or(kNull);
    f.wind_speed = facts.wind_speed.value_or(kNull);
    f.wind_direction = facts.wind_direction.value_or(kNull);
    f.turbulence = facts.turbulence_w20.value_or(kNull);
    f.has_outcome = facts.outcome.has_value();
    if (f.has_outcome) f.outcome = *facts.outcome;
  }
  return flights;
}

// Where the rows go: the writer into the output file, or a visitor of numbers.
struct Sink {
  const RowVisitor* visit = nullptr;
};

// The schema's columns less o.drop (a name it lacks is refused).
std::vector<d::ColumnDef> kept_columns(const Options& o) {
  std::vector<d::ColumnDef> defs = d::column_defs(o.schema);
  for (const std::string& name : o.drop) {
    const auto it = std::find_if(defs.begin(), defs.end(), [&](const d::ColumnDef& c) { return c.column.name == name; });
    if (it == defs.end()) {
      std::string have;
      for (const std::string& n : column_names(o.schema)) have += (have.empty() ? "" : ", ") + n;
      throw std::runtime_error("cannot leave out column '" + name + "': --schema " + schema_name(o.schema) +
                               " has no such column (it has " + have + ")");
    }
    defs.erase(it);
  }
  if (defs.empty()) throw std::runtime_error("every column of --schema " + std::string(schema_name(o.schema)) + " left out: nothing to export");
  return defs;
}

// The ARFF header's lines on what the file leaves out.
std::string header_note(const Options& o) {
  std::string note;
  if (o.rate_hz > 0) {
    note += "% Decimated: per flight its first IMU sample, then the first at or after each further 1/" +
            format_number(o.rate_hz) + " s (--rate " + format_number(o.rate_hz) + ").\n";
  } else if (o.rows_per_flight > 0) {
    note += "% Decimated: per flight " + std::to_string(o.rows_per_flight) +
            " IMU samples spread evenly over its samples, floor(k n / " + std::to_string(o.rows_per_flight) +
            ") of its n (--rows-per-flight " + std::to_string(o.rows_per_flight) + "; all of them when n <= " +
            std::to_string(o.rows_per_flight) + ").\n";
  }
  if (!o.drop.empty()) {
    std::string names;
    for (const std::string& n : o.drop) names += (names.empty() ? "" : ", ") + n;
    note += "% Left out: " + names + " (--drop).\n";
  }
  return note;
}

// Per flight, which IMU samples an export keeps (Options::rate_hz,
// rows_per_flight); fed the flight's samples in order, once each.
class Decimator {
 public:
  Decimator(const Options& o, SQLite::Database& db) : rate_hz_(o.rate_hz), n_(o.rows_per_flight) {
    if (n_ > 0) counts_ = recording::queries::imu_counts(db, o.flights);
  }
  void start_flight(std::int64_t flight, std::int64_t first_stamp_ns) {
    index_ = 0, next_k_ = 0, k_ = 0, first_ns_ = first_stamp_ns;
    const auto it = counts_.find(flight);
    count_ = it == counts_.end() ? 0 : it->second;
  }
  bool keep(std::int64_t stamp_ns) {
    const std::uint64_t i = index_++;
    if (n_ > 0) {
      if (next_k_ >= n_ || i < target(next_k_)) return false;
      while (next_k_ < n_ && target(next_k_) <= i) ++next_k_;
      return true;
    }
    if (rate_hz_ > 0) {
      if (stamp_ns < at(k_)) return false;
      while (at(k_) <= stamp_ns) ++k_;
      return true;
    }
    return true;
  }

 private:
  std::uint64_t target(std::uint64_t k) const {
    return k * count_ / n_;  // k < n_ <= 2^31 and count_ < 2^32 samples: no overflow
  }
  std::int64_t at(std::uint64_t k) const {
    return first_ns_ + static_cast<std::int64_t>(std::llround(static_cast<double>(k) * 1e9 / rate_hz_));
  }
  double rate_hz_;
  std::uint64_t n_;
  std::map<std::int64_t, std::uint64_t> counts_;
  std::uint64_t count_ = 0, index_ = 0, next_k_ = 0, k_ = 0;
  std::int64_t first_ns_ = 0;
};

Stats run(const Options& o, SQLite::Database& db, const Sink& sink) {
  const auto t0 = std::chrono::steady_clock::now();
  Stats stats;
  // Reads through a read-only memory map (SQLite caps its size) and a bounded
  // page cache: the joins look rows up by rowid all over the file, and a pread()
  // per page was a third of the time. Per connection; the file is not touched.
  // The mapped pages count in the process's RSS but are the kernel's page cache.
  db.exec("PRAGMA mmap_size=" + std::to_string(std::int64_t{1} << 40));
  db.exec("PRAGMA cache_size=-65536");
  // The SQL below reads the rows encoding; a compact recording's chosen
  // flights are expanded into it first (TEMP tables of this connection).
  recording::expand_streams(db, o.flights);
  stats.indexed = recording::queries::streams_indexed(db);
  recording::queries::require_imu(db, o.in, o.flights);
  const std::map<std::int64_t, FlightRow> flights = load_flights(db);
  const bool full = o.schema == Schema::kFull;

  SQLite::Statement imu = recording::queries::imu_with_truth(db, o.flights);
  if (!imu.executeStep()) {
    throw std::runtime_error(o.in + ": no IMU rows" +
                             (o.flights.empty() ? std::string() : " for the chosen flights") + ": nothing to export");
  }
  // Each merged stream's latest row at or before an IMU stamp; a wind change
  // or a gain switch from the step it acts on (queries.hpp).
  Latest<StateRow> states(recording::queries::states(db, o.flights), load_state);
  Latest<WindRow> winds(recording::queries::acting_winds(db, o.flights), load_wind);
  std::optional<Latest<CommandRow>> commands;
  std::optional<Latest<GainRow>> gains;
  if (full) {
    commands.emplace(recording::queries::commands(db, o.flights), load_command);
    gains.emplace(recording::queries::acting_gains(db, o.flights), load_gain);
  }

  const Labels labels;
  if (o.rate_hz > 0 && o.rows_per_flight > 0) throw std::runtime_error("decimate by --rate or by --rows-per-flight, not both");
  if (!(o.rate_hz >= 0) || !std::isfinite(o.rate_hz)) throw std::runtime_error("--rate must be a positive number of Hz");
  Decimator decimator(o, db);
  const Writer writer(o.format, o.schema, sink.visit ? d::column_defs(o.schema) : kept_columns(o), header_note(o));
  std::optional<d::OutputFile> out;
  std::string scratch;
  if (!sink.visit) out.emplace(o.out);
  std::string& buf = out ? out->buffer() : scratch;
  if (out) writer.header(buf, o.in);
  const std::vector<d::ColumnDef> defs = d::column_defs(o.schema);
  std::vector<double> values(defs.size());

  Row r;
  std::int64_t last_flight = 0, last_seq = 0;
  bool first = true;
  std::string condition;
  do {
    r.flight = imu.getColumn(0).getInt64();
    r.seq = imu.getColumn(1).getInt64();
    if (!first && r.flight == last_flight && r.seq == last_seq) {
      ++stats.duplicates;
      continue;
    }
    r.stamp_ns = imu.getColumn(2).getInt64();
    if (first || r.flight != last_flight) {
      ++stats.flights;
      const auto it = flights.find(r.flight);
      r.info = it == flights.end() ? nullptr : &it->second;
      decimator.start_flight(r.flight, r.stamp_ns);
    }
    first = false;
    last_flight = r.flight;
    last_seq = r.seq;
    if (!decimator.keep(r.stamp_ns)) {
      ++stats.decimated;
      continue;
    }
    r.time = static_cast<double>(r.stamp_ns) * 1e-9;
    for (int i = 0; i < 6; ++i) r.imu[i] = real(imu.getColumn(3 + i));
    const SQLite::Column cond = imu.getColumn(9);
    r.condition = nullptr;
    r.label = nullptr;
    r.rotor = real(imu.getColumn(10));
    r.severity = real(imu.getColumn(11));
    if (!cond.isNull()) {
      condition.assign(cond.getText(), static_cast<std::size_t>(cond.getBytes()));
      labels.apply(r, condition, r.rotor);
    }
    r.state = states.advance(r.flight, r.stamp_ns);
    if (const WindRow* w = winds.advance(r.flight, r.stamp_ns)) {
      r.wind_speed = w->speed;
      r.wind_direction = w->direction;
      r.turbulence = w->turbulence;
    } else if (r.info) {
      r.wind_speed = r.info->wind_speed;
      r.wind_direction = r.info->wind_direction;
      r.turbulence = r.info->turbulence;
    } else {
      r.wind_speed = r.wind_direction = r.turbulence = kNull;
    }
    if (full) {
      r.command = commands->advance(r.flight, r.stamp_ns);
      r.gains = gains->advance(r.flight, r.stamp_ns);
    }
    if (sink.visit) {
      for (std::size_t i = 0; i < defs.size(); ++i) {
        const Value v = get(r, defs[i]);
        values[i] = v.kind == Value::Kind::kReal      ? v.real
                    : v.kind == Value::Kind::kInteger ? static_cast<double>(v.integer)
                                                      : kNull;
      }
      (*sink.visit)(NumericRow{r.flight, r.stamp_ns, values.data(), values.size(),
                               r.label ? std::string_view(*r.label) : std::string_view()});
    } else {
      writer.row(buf, r);
      out->maybe_flush();
    }
    if ((stats.rows++ & 0xfff) == 0 && o.stop && o.stop()) {
      throw std::runtime_error("export to '" + o.out + "' interrupted; nothing written");
    }
  } while (imu.executeStep());

  if (out) out->commit();
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return stats;
}

}  // namespace

Stats visit_rows(const Options& o, const RowVisitor& visit) {
  std::unique_ptr<SQLite::Database> db = recording::open_recording(o.in);
  try {
    return run(o, *db, Sink{&visit});
  } catch (const SQLite::Exception& e) {
    throw std::runtime_error(o.in + ": " + e.what());
  }
}

Stats export_recording(const Options& o) {
  namespace fs = std::filesystem;
  std::unique_ptr<SQLite::Database> db = recording::open_recording(o.in);
  std::error_code ec;
  if (fs::exists(o.out, ec) && fs::equivalent(o.in, o.out, ec)) {
    throw std::runtime_error("cannot write '" + o.out + "': it is the recording being exported");
  }
  try {
    return run(o, *db, Sink{});
  } catch (const SQLite::Exception& e) {
    throw std::runtime_error(o.in + ": " + e.what());
  }
}

}  // namespace rotorguard::exporter
