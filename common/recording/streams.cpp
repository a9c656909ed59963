#include "recording/streams.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "dynamics/rotor_fault.hpp"

namespace rotorguard::recording {
namespace {

std::int64_t i64(std::uint64_t v) { return static_cast<std::int64_t>(v); }
std::uint64_t u64(std::int64_t v) { return static_cast<std::uint64_t>(v); }
double real(const SQLite::Column& c) { return c.isNull() ? std::numeric_limits<double>::quiet_NaN() : c.getDouble(); }

std::string state_columns() {
  std::string s;
  for (const char* c : kStateColumns) s += std::string(", ") + c;
  return s;
}

// A ground-truth chunk from before each rotor's truth was recorded: its
// columns (seq, stamp; severity; condition, rotor) widened to today's, each
// rotor's condition and effectiveness taken from the label.
constexpr std::uint8_t kLegacyTruthShape[3] = {2, 1, 2};
void widen_legacy_truth(chunk::Columns& c) {
  c.reals.resize(5);
  c.codes.resize(6);
  for (std::size_t k = 0; k < 4; ++k) {
    c.reals[1 + k].resize(c.samples);
    c.codes[2 + k].resize(c.samples);
  }
  for (std::size_t i = 0; i < c.samples; ++i) {
    TruthRow t;
    t.severity = c.reals[0][i];
    t.condition = c.codes[0][i];
    t.rotor = c.codes[1][i];
    per_rotor_from_label(t);
    for (std::size_t k = 0; k < 4; ++k) {
      c.reals[1 + k][i] = t.effectiveness[k];
      c.codes[2 + k][i] = static_cast<std::uint8_t>(t.conditions[k]);
    }
  }
}

// Every chunk of the stream (of one flight, or of all), in flight order and
// within a flight in the order written; `fn(flight, columns)` per chunk.
void chunks(SQLite::Database& db, Stream s, std::optional<std::uint32_t> only,
            const std::function<void(std::uint32_t, const chunk::Columns&)>& fn) {
  const detail::Shape& sh = detail::shape(s);
  SQLite::Statement q(db, std::string("SELECT flight, data, rowid FROM chunks WHERE stream = ?1") +
                              (only ? " AND flight = ?2" : "") + " ORDER BY flight, first_stamp_ns, rowid");
  q.bind(1, stream_name(s));
  if (only) q.bind(2, static_cast<std::int64_t>(*only));
  chunk::Columns c;
  while (q.executeStep()) {
    const auto flight = static_cast<std::uint32_t>(q.getColumn(0).getInt64());
    const SQLite::Column blob = q.getColumn(1);
    try {
      const auto* bytes = static_cast<const std::uint8_t*>(blob.getBlob());
      const bool legacy = s == Stream::kGroundTruth && blob.getBytes() > 10 &&
                          std::equal(kLegacyTruthShape, kLegacyTruthShape + 3, bytes + 8);
      if (legacy) {
        chunk::decode(bytes, static_cast<std::size_t>(blob.getBytes()), 2, 1, 2, c);
        widen_legacy_truth(c);
      } else {
        chunk::decode(blob.getBlob(), static_cast<std::size_t>(blob.getBytes()), sh.ints, sh.reals, sh.codes, c);
      }
    } catch (const chunk::Error& e) {
      throw std::runtime_error(db.getFilename() + ": chunks row " + std::to_string(q.getColumn(2).getInt64()) +
                               " (" + stream_name(s) + ", flight " + std::to_string(flight) + "): " + e.what());
    }
    fn(flight, c);
  }
}

// Collects a compact stream flight by flight; rows of one flight sorted by `key`
// (chunks written out of order, a restarted recorder's, are put in order).
template <typename Row, typename Convert, typename Key>
void compact_scan(SQLite::Database& db, Stream s, std::optional<std::uint32_t> only, Convert convert, Key key,
                  const std::function<void(std::uint32_t, std::vector<Row>&)>& fn) {
  std::vector<Row> rows;
  std::optional<std::uint32_t> current;
  const auto flush = [&] {
    if (!current) return;
    if (!std::is_sorted(rows.begin(), rows.end(), [&](const Row& a, const Row& b) { return key(a) < key(b); })) {
      std::stable_sort(rows.begin(), rows.end(), [&](const Row& a, const Row& b) { return key(a) < key(b); });
    }
    fn(*current, rows);
    rows.clear();
  };
  chunks(db, s, only, [&](std::uint32_t flight, const chunk::Columns& c) {
    if (current != flight) {
      flush();
      current = flight;
    }
    if (rows.capacity() < rows.size() + c.samples) rows.reserve(std::max(2 * rows.capacity(), rows.size() + c.samples));
    for (std::size_t i = 0; i < c.samples; ++i) rows.push_back(convert(c, i));
  });
  flush();
}

ImuRow imu_row(const chunk::Columns& c, std::size_t i) {
  ImuRow r;
  r.seq = u64(c.ints[0][i]);
  r.stamp_ns = u64(c.ints[1][i]);
  for (std::size_t k = 0; k < 6; ++k) r.v[k] = c.reals[k][i];
  return r;
}
TruthRow truth_row(const chunk::Columns& c, std::size_t i) {
  TruthRow r;
  r.seq = u64(c.ints[0][i]);
  r.stamp_ns = u64(c.ints[1][i]);
  r.severity = c.reals[0][i];
  r.condition = c.codes[0][i];
  r.rotor = c.codes[1][i];
  for (std::size_t k = 0; k < 4; ++k) {
    r.effectiveness[k] = c.reals[1 + k][i];
    r.conditions[k] = c.codes[2 + k][i];
  }
  return r;
}
StateRow state_row(const chunk::Columns& c, std::size_t i) {
  StateRow r;
  r.stamp_ns = u64(c.ints[0][i]);
  for (std::size_t k = 0; k < 22; ++k) r.v[k] = c.reals[k][i];
  r.phase = c.codes[0][i];
  return r;
}
CommandRow command_row(const chunk::Columns& c, std::size_t i) {
  CommandRow r;
  r.stamp_ns = u64(c.ints[0][i]);
  for (std::size_t k = 0; k < 4; ++k) r.u[k] = c.reals[k][i];
  return r;
}

int condition_code(const std::string& text) {
  const auto c = dynamics::parse_condition(text);
  return c ? static_cast<int>(*c) : -1;
}

// A rows file's per-rotor truth columns, or NULLs where it has none (a
// recording from before them).
std::string rotor_columns(SQLite::Database& db, const char* prefix) {
  SQLite::Statement q(db, "SELECT count(*) FROM pragma_table_info('ground_truth') WHERE name = 'effectiveness_4'");
  q.executeStep();
  std::string s;
  for (const char* c : {"condition_", "effectiveness_"})
    for (int k = 1; k <= 4; ++k)
      s += q.getColumn(0).getInt() ? std::string(", ") + prefix + c + std::to_string(k) : std::string(", NULL");
  return s;
}

// Reads what rotor_columns() selected, from column `at` on.
void read_rotor_columns(SQLite::Statement& q, int at, TruthRow& t) {
  if (q.getColumn(at).isNull() && q.getColumn(at + 4).isNull()) {
    per_rotor_from_label(t);
    return;
  }
  for (int k = 0; k < 4; ++k) {
    t.conditions[std::size_t(k)] = condition_code(q.getColumn(at + k).getString());
    t.effectiveness[std::size_t(k)] = real(q.getColumn(at + 4 + k));
  }
}

// A rows-encoded stream, flight by flight: `sql` selects flight first, then
// what `convert` reads, ordered by flight.
template <typename Row, typename Convert>
void rows_scan(SQLite::Database& db, const std::string& sql, std::optional<std::uint32_t> only, Convert convert,
               const std::function<void(std::uint32_t, std::vector<Row>&)>& fn) {
  SQLite::Statement q(db, sql);
  if (only) q.bind(1, static_cast<std::int64_t>(*only));
  std::vector<Row> rows;
  std::optional<std::uint32_t> current;
  while (q.executeStep()) {
    const auto flight = static_cast<std::uint32_t>(q.getColumn(0).getInt64());
    if (current != flight) {
      if (current) fn(*current, rows);
      rows.clear();
      current = flight;
    }
    rows.push_back(convert(q));
  }
  if (current) fn(*current, rows);
}

// A condition code as its name, or NULL for one outside the six.
void bind_condition(SQLite::Statement& q, int at, int code) {
  if (code >= 0 && code <= static_cast<int>(dynamics::FaultCondition::kFailure)) {
    q.bind(at, dynamics::condition_name(static_cast<dynamics::FaultCondition>(code)));
  } else {
    q.bind(at);
  }
}

std::string where(std::optional<std::uint32_t> only, const char* prefix = "") {
  return only ? std::string(" WHERE ") + prefix + "flight = ?1" : std::string();
}

}  // namespace

const std::array<const char*, 22> kStateColumns = {
    "position_n", "position_e",    "position_d",    "velocity_n",    "velocity_e",      "velocity_d",
    "qw",         "qx",            "qy",            "qz",            "p",               "q",
    "r",          "rotor_speed_1", "rotor_speed_2", "rotor_speed_3", "rotor_speed_4",   "battery_voltage",
    "battery_current", "wind_n",   "wind_e",        "wind_d"};

const char* stream_name(Stream s) {
  switch (s) {
    case Stream::kImu: return "imu";
    case Stream::kGroundTruth: return "ground_truth";
    case Stream::kState: return "state";
    case Stream::kMotorCommand: return "motor_command";
  }
  return "?";
}

const char* encoding_name(Encoding e) { return e == Encoding::kRows ? "rows" : "compact"; }

void per_rotor_from_label(TruthRow& t) {
  const bool known = t.condition >= 0 && t.condition <= static_cast<int>(dynamics::FaultCondition::kFailure);
  for (int k = 0; k < 4; ++k) {
    const bool faulty = known && t.rotor == k + 1;
    t.conditions[std::size_t(k)] = faulty ? t.condition : 0;
    t.effectiveness[std::size_t(k)] =
        faulty ? dynamics::remaining_effectiveness(static_cast<dynamics::FaultCondition>(t.condition), t.severity) : 1.0;
  }
}

Encoding parse_encoding(const std::string& text) {
  if (text == "rows") return Encoding::kRows;
  if (text == "compact") return Encoding::kCompact;
  throw std::invalid_argument("encoding '" + text + "': expected compact or rows");
}

Encoding encoding_of(SQLite::Database& db) {
  SQLite::Statement q(db, "SELECT value FROM meta WHERE key='format'");
  if (!q.executeStep()) throw std::runtime_error(db.getFilename() + ": no format entry in its meta table");
  return std::stoi(q.getColumn(0).getString()) >= 2 ? Encoding::kCompact : Encoding::kRows;
}

const char* phase_name(int phase) {
  static const char* const names[] = {"landed", "airborne", "crashed", "finished"};
  return phase >= 0 && phase < 4 ? names[phase] : "?";
}

int parse_phase(const std::string& name) {
  for (int p = 0; p < 4; ++p)
    if (name == phase_name(p)) return p;
  return -1;
}

namespace detail {
const Shape& shape(Stream s) {
  static const Shape imu{2, 6, 0, {-17, -17, -17, -14, -14, -14}};
  static const Shape truth{2, 5, 6, {-20, -20, -20, -20, -20}};
  static const Shape state{1, 22, 1, {-16, -16, -16, -16, -16, -16, -24, -24, -24, -24, -17,
                                      -17, -17, -10, -10, -10, -10, -14, -12, -14, -14, -14}};
  static const Shape command{1, 4, 0, {-20, -20, -20, -20}};
  switch (s) {
    case Stream::kImu: return imu;
    case Stream::kGroundTruth: return truth;
    case Stream::kState: return state;
    case Stream::kMotorCommand: return command;
  }
  return imu;
}
}  // namespace detail

void scan_imu_only(SQLite::Database& db, const std::function<void(std::uint32_t, const std::vector<ImuRow>&)>& fn,
                   std::optional<std::uint32_t> only) {
  const std::function<void(std::uint32_t, std::vector<ImuRow>&)> f = [&](std::uint32_t id, std::vector<ImuRow>& r) {
    fn(id, r);
  };
  if (encoding_of(db) == Encoding::kCompact) {
    compact_scan<ImuRow>(db, Stream::kImu, only, imu_row, [](const ImuRow& r) { return r.seq; }, f);
    return;
  }
  rows_scan<ImuRow>(db,
                    "SELECT flight, seq, stamp_ns, gyro_x, gyro_y, gyro_z, accel_x, accel_y, accel_z FROM imu" +
                        where(only) + " ORDER BY flight, seq",
                    only,
                    [](SQLite::Statement& q) {
                      ImuRow r;
                      r.seq = u64(q.getColumn(1).getInt64());
                      r.stamp_ns = u64(q.getColumn(2).getInt64());
                      for (int k = 0; k < 6; ++k) r.v[std::size_t(k)] = real(q.getColumn(3 + k));
                      return r;
                    },
                    f);
}

void scan_truth(SQLite::Database& db, const std::function<void(std::uint32_t, const std::vector<TruthRow>&)>& fn,
                std::optional<std::uint32_t> only) {
  const std::function<void(std::uint32_t, std::vector<TruthRow>&)> f = [&](std::uint32_t id,
                                                                           std::vector<TruthRow>& r) { fn(id, r); };
  if (encoding_of(db) == Encoding::kCompact) {
    compact_scan<TruthRow>(db, Stream::kGroundTruth, only, truth_row, [](const TruthRow& r) { return r.seq; }, f);
    return;
  }
  rows_scan<TruthRow>(db,
                      "SELECT flight, seq, stamp_ns, condition, rotor, severity" + rotor_columns(db, "") +
                          " FROM ground_truth" + where(only) + " ORDER BY flight, seq",
                      only,
                      [](SQLite::Statement& q) {
                        TruthRow r;
                        r.seq = u64(q.getColumn(1).getInt64());
                        r.stamp_ns = u64(q.getColumn(2).getInt64());
                        r.condition = condition_code(q.getColumn(3).getString());
                        r.rotor = q.getColumn(4).getInt();
                        r.severity = real(q.getColumn(5));
                        read_rotor_columns(q, 6, r);
                        return r;
                      },
                      f);
}

void scan_imu(SQLite::Database& db, const ImuScan& fn, std::optional<std::uint32_t> only) {
  std::vector<const TruthRow*> matched;
  std::vector<TruthRow> truth;  // the flight's, that `matched` points into
  std::vector<ImuRow> imu;
  if (encoding_of(db) == Encoding::kRows) {
    // One join: no index is needed (a recording whose recorder was killed has none).
    SQLite::Statement q(db,
                        "SELECT i.flight, i.seq, i.stamp_ns, i.gyro_x, i.gyro_y, i.gyro_z, i.accel_x, i.accel_y, "
                        "i.accel_z, g.seq IS NOT NULL, g.stamp_ns, g.condition, g.rotor, g.severity" +
                            rotor_columns(db, "g.") +
                            " FROM imu i LEFT JOIN ground_truth g ON g.flight = i.flight AND g.seq = i.seq" +
                            where(only, "i.") + " ORDER BY i.flight, i.seq");
    if (only) q.bind(1, static_cast<std::int64_t>(*only));
    std::vector<std::ptrdiff_t> at;  // imu[i]'s truth in `truth`, or -1
    std::optional<std::uint32_t> current;
    const auto flush = [&] {
      matched.resize(imu.size());
      for (std::size_t i = 0; i < imu.size(); ++i) matched[i] = at[i] < 0 ? nullptr : &truth[std::size_t(at[i])];
      fn(*current, imu, matched);
    };
    while (q.executeStep()) {
      const auto flight = static_cast<std::uint32_t>(q.getColumn(0).getInt64());
      if (current != flight) {
        if (current) flush();
        imu.clear();
        truth.clear();
        at.clear();
        current = flight;
      }
      ImuRow r;
      r.seq = u64(q.getColumn(1).getInt64());
      r.stamp_ns = u64(q.getColumn(2).getInt64());
      for (int k = 0; k < 6; ++k) r.v[std::size_t(k)] = real(q.getColumn(3 + k));
      imu.push_back(r);
      if (q.getColumn(9).getInt()) {
        TruthRow t;
        t.seq = r.seq;
        t.stamp_ns = u64(q.getColumn(10).getInt64());
        t.condition = condition_code(q.getColumn(11).getString());
        t.rotor = q.getColumn(12).getInt();
        t.severity = real(q.getColumn(13));
        read_rotor_columns(q, 14, t);
        at.push_back(static_cast<std::ptrdiff_t>(truth.size()));
        truth.push_back(t);
      } else {
        at.push_back(-1);
      }
    }
    if (current) flush();
    return;
  }
  // Each flight's chunks decoded into buffers kept from flight to flight (a
  // flight's samples are megabytes: allocated once, not per flight).
  const auto collect = [&](Stream s, std::uint32_t id, auto& rows, auto convert) {
    rows.clear();
    chunks(db, s, id, [&](std::uint32_t, const chunk::Columns& c) {
      for (std::size_t i = 0; i < c.samples; ++i) rows.push_back(convert(c, i));
    });
    const auto by_seq = [](const auto& x, const auto& y) { return x.seq < y.seq; };
    if (!std::is_sorted(rows.begin(), rows.end(), by_seq)) std::stable_sort(rows.begin(), rows.end(), by_seq);
  };
  const auto ids = only ? std::vector<std::uint32_t>{*only} : flights_with(db, Stream::kImu);
  for (const std::uint32_t id : ids) {
    collect(Stream::kImu, id, imu, imu_row);
    if (imu.empty()) continue;
    collect(Stream::kGroundTruth, id, truth, truth_row);
    matched.assign(imu.size(), nullptr);
    std::size_t j = 0;
    for (std::size_t i = 0; i < imu.size(); ++i) {
      while (j < truth.size() && truth[j].seq < imu[i].seq) ++j;
      if (j < truth.size() && truth[j].seq == imu[i].seq) matched[i] = &truth[j];
    }
    fn(id, imu, matched);
  }
}

void scan_states(SQLite::Database& db, const std::function<void(std::uint32_t, const std::vector<StateRow>&)>& fn,
                 std::optional<std::uint32_t> only) {
  const std::function<void(std::uint32_t, std::vector<StateRow>&)> f = [&](std::uint32_t id,
                                                                           std::vector<StateRow>& r) { fn(id, r); };
  if (encoding_of(db) == Encoding::kCompact) {
    compact_scan<StateRow>(db, Stream::kState, only, state_row, [](const StateRow& r) { return r.stamp_ns; }, f);
    return;
  }
  rows_scan<StateRow>(db,
                      "SELECT flight, stamp_ns" + state_columns() + ", phase FROM state" + where(only) +
                          " ORDER BY flight, stamp_ns, rowid",
                      only,
                      [](SQLite::Statement& q) {
                        StateRow r;
                        r.stamp_ns = u64(q.getColumn(1).getInt64());
                        for (int k = 0; k < 22; ++k) r.v[std::size_t(k)] = real(q.getColumn(2 + k));
                        r.phase = parse_phase(q.getColumn(24).getString());
                        return r;
                      },
                      f);
}

void scan_commands(SQLite::Database& db,
                   const std::function<void(std::uint32_t, const std::vector<CommandRow>&)>& fn,
                   std::optional<std::uint32_t> only) {
  const std::function<void(std::uint32_t, std::vector<CommandRow>&)> f =
      [&](std::uint32_t id, std::vector<CommandRow>& r) { fn(id, r); };
  if (encoding_of(db) == Encoding::kCompact) {
    compact_scan<CommandRow>(db, Stream::kMotorCommand, only, command_row,
                             [](const CommandRow& r) { return r.stamp_ns; }, f);
    return;
  }
  rows_scan<CommandRow>(db,
                        "SELECT flight, stamp_ns, u1, u2, u3, u4 FROM motor_command" + where(only) +
                            " ORDER BY flight, stamp_ns, rowid",
                        only,
                        [](SQLite::Statement& q) {
                          CommandRow r;
                          r.stamp_ns = u64(q.getColumn(1).getInt64());
                          for (int k = 0; k < 4; ++k) r.u[std::size_t(k)] = real(q.getColumn(2 + k));
                          return r;
                        },
                        f);
}

std::vector<ImuRow> read_imu(SQLite::Database& db, std::uint32_t flight) {
  std::vector<ImuRow> out;
  scan_imu_only(db, [&](std::uint32_t, const std::vector<ImuRow>& r) { out = r; }, flight);
  return out;
}
std::vector<StateRow> read_states(SQLite::Database& db, std::uint32_t flight) {
  std::vector<StateRow> out;
  scan_states(db, [&](std::uint32_t, const std::vector<StateRow>& r) { out = r; }, flight);
  return out;
}
std::vector<CommandRow> read_commands(SQLite::Database& db, std::uint32_t flight) {
  std::vector<CommandRow> out;
  scan_commands(db, [&](std::uint32_t, const std::vector<CommandRow>& r) { out = r; }, flight);
  return out;
}

std::uint64_t count_samples(SQLite::Database& db, Stream s, std::optional<std::uint32_t> only) {
  const bool compact = encoding_of(db) == Encoding::kCompact;
  SQLite::Statement q(db, compact ? std::string("SELECT coalesce(sum(samples), 0) FROM chunks WHERE stream = ?2") +
                                        (only ? " AND flight = ?1" : "")
                                  : std::string("SELECT count(*) FROM ") + stream_name(s) + where(only));
  if (only) q.bind(1, static_cast<std::int64_t>(*only));
  if (compact) q.bind(2, stream_name(s));
  q.executeStep();
  return u64(q.getColumn(0).getInt64());
}

std::vector<std::uint32_t> flights_with(SQLite::Database& db, Stream s) {
  const bool compact = encoding_of(db) == Encoding::kCompact;
  SQLite::Statement q(db, compact ? std::string("SELECT DISTINCT flight FROM chunks WHERE stream = ? ORDER BY flight")
                                  : std::string("SELECT DISTINCT flight FROM ") + stream_name(s) + " ORDER BY flight");
  if (compact) q.bind(1, stream_name(s));
  std::vector<std::uint32_t> out;
  while (q.executeStep()) out.push_back(static_cast<std::uint32_t>(q.getColumn(0).getInt64()));
  return out;
}

void expand_streams(SQLite::Database& db, const std::vector<std::uint32_t>& flights) {
  if (encoding_of(db) == Encoding::kRows) return;
  // Each stream's flights (all, or those asked for), scanned one at a time.
  const auto each = [&](Stream s, const auto& scan) {
    if (flights.empty()) {
      scan(std::optional<std::uint32_t>{});
      return;
    }
    const std::vector<std::uint32_t> have = flights_with(db, s);
    for (const std::uint32_t f : flights)
      if (std::binary_search(have.begin(), have.end(), f)) scan(std::optional<std::uint32_t>{f});
  };
  db.exec("CREATE TEMP TABLE imu(flight INTEGER, seq INTEGER, stamp_ns INTEGER, gyro_x REAL, gyro_y REAL, "
          "gyro_z REAL, accel_x REAL, accel_y REAL, accel_z REAL)");
  db.exec("CREATE TEMP TABLE ground_truth(flight INTEGER, seq INTEGER, stamp_ns INTEGER, condition TEXT, "
          "rotor INTEGER, severity REAL, condition_1 TEXT, condition_2 TEXT, condition_3 TEXT, condition_4 TEXT, "
          "effectiveness_1 REAL, effectiveness_2 REAL, effectiveness_3 REAL, effectiveness_4 REAL)");
  // The rows encoding's column order: phase after the rotor speeds.
  std::string cols;
  for (const char* c : kStateColumns) {
    cols += std::string(", ") + c + " REAL";
    if (std::string(c) == "rotor_speed_4") cols += ", phase TEXT";
  }
  db.exec("CREATE TEMP TABLE state(flight INTEGER, stamp_ns INTEGER" + cols + ")");
  db.exec("CREATE TEMP TABLE motor_command(flight INTEGER, stamp_ns INTEGER, u1 REAL, u2 REAL, u3 REAL, u4 REAL)");
  SQLite::Transaction tx(db);
  {
    SQLite::Statement ins(db, "INSERT INTO temp.imu VALUES(?,?,?,?,?,?,?,?,?)");
    each(Stream::kImu, [&](std::optional<std::uint32_t> only) { scan_imu_only(db, [&](std::uint32_t flight, const std::vector<ImuRow>& rows) {
      for (const ImuRow& r : rows) {
        ins.bind(1, static_cast<std::int64_t>(flight));
        ins.bind(2, i64(r.seq));
        ins.bind(3, i64(r.stamp_ns));
        for (int k = 0; k < 6; ++k) ins.bind(4 + k, r.v[std::size_t(k)]);
        ins.exec();
        ins.reset();
      }
    }, only); });
  }
  {
    SQLite::Statement ins(db, "INSERT INTO temp.ground_truth VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
    each(Stream::kGroundTruth, [&](std::optional<std::uint32_t> only) { scan_truth(db, [&](std::uint32_t flight, const std::vector<TruthRow>& rows) {
      for (const TruthRow& r : rows) {
        ins.bind(1, static_cast<std::int64_t>(flight));
        ins.bind(2, i64(r.seq));
        ins.bind(3, i64(r.stamp_ns));
        bind_condition(ins, 4, r.condition);
        ins.bind(5, r.rotor);
        ins.bind(6, r.severity);
        for (int k = 0; k < 4; ++k) {
          bind_condition(ins, 7 + k, r.conditions[std::size_t(k)]);
          ins.bind(11 + k, r.effectiveness[std::size_t(k)]);
        }
        ins.exec();
        ins.reset();
      }
    }, only); });
  }
  {
    std::string marks = "?,?";
    for (std::size_t k = 0; k < kStateColumns.size() + 1; ++k) marks += ",?";
    std::string names = "flight, stamp_ns";
    for (const char* c : kStateColumns) names += std::string(", ") + c;
    SQLite::Statement ins(db, "INSERT INTO temp.state(" + names + ", phase) VALUES(" + marks + ")");
    each(Stream::kState, [&](std::optional<std::uint32_t> only) { scan_states(db, [&](std::uint32_t flight, const std::vector<StateRow>& rows) {
      for (const StateRow& r : rows) {
        ins.bind(1, static_cast<std::int64_t>(flight));
        ins.bind(2, i64(r.stamp_ns));
        for (int k = 0; k < 22; ++k) ins.bind(3 + k, r.v[std::size_t(k)]);
        ins.bind(25, phase_name(r.phase));
        ins.exec();
        ins.reset();
      }
    }, only); });
  }
  {
    SQLite::Statement ins(db, "INSERT INTO temp.motor_command VALUES(?,?,?,?,?,?)");
    each(Stream::kMotorCommand, [&](std::optional<std::uint32_t> only) { scan_commands(db, [&](std::uint32_t flight, const std::vector<CommandRow>& rows) {
      for (const CommandRow& r : rows) {
        ins.bind(1, static_cast<std::int64_t>(flight));
        ins.bind(2, i64(r.stamp_ns));
        for (int k = 0; k < 4; ++k) ins.bind(3 + k, r.u[std::size_t(k)]);
        ins.exec();
        ins.reset();
      }
    }, only); });
  }
  db.exec("CREATE INDEX temp.imu_by_flight ON imu(flight, seq);"
          "CREATE INDEX temp.ground_truth_by_flight ON ground_truth(flight, seq);"
          "CREATE INDEX temp.state_by_flight ON state(flight, stamp_ns);"
          "CREATE INDEX temp.motor_command_by_flight ON motor_command(flight, stamp_ns);");
  tx.commit();
}

}  // namespace rotorguard::recording
