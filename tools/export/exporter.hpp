// rotorguard-export: a recording (recording.hpp) as one table with a row per IMU
// sample, ordered by flight then seq, in CSV (RFC 4180) or ARFF (WEKA).
//
// Two column sets:
//  - paper: the 26 columns of the paper's dataset, in its order (docs/architecture.md), SI
//    units and radians;
//  - full:  every recorded column of the sample, its label, the latest state and
//    motor command at its stamp and the flight's settings in force, for our tools.
// columns() lists either set with units and meanings; describe_columns() is that
// list as --help prints it.
//
// Joins, all by flight: the IMU sample's ground_truth row (same seq); the latest
// state and motor_command with stamp_ns <= the sample's stamp_ns; the latest
// wind_changes / gain_switches row with at <= the sample's time (at is rounded to
// whole ns, so an event at a sample's stamp applies to that sample), else the
// flights row's settings. Every table is read through one ordered cursor (the
// recording's (flight, seq|stamp_ns) indices), merged in step: memory does not
// grow with the recording.
//
// Missing values (no state yet, no command yet, no flights row, NULL, NaN, inf):
// an empty CSV field, `?` in ARFF.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace rotorguard::exporter {

enum class Format { kCsv, kArff };
enum class Schema { kPaper, kFull };

Format parse_format(const std::string& name);  // "csv", "arff"; throws std::invalid_argument
Schema parse_schema(const std::string& name);  // "paper", "full"; throws std::invalid_argument
const char* schema_name(Schema s) noexcept;

// How a column is declared in ARFF: numeric, nominal (closed set of values) or string.
enum class ColumnType { kNumeric, kNominal, kString };

struct Column {
  std::string name;
  ColumnType type = ColumnType::kNumeric;
  std::vector<std::string> values;  // kNominal: every value it can take, in ARFF order
  std::string unit;                 // "m/s", "rad", ...; empty for counts, ids and text
  std::string meaning;              // one line, for --help
};

// The columns of a schema, in file order.
std::vector<Column> columns(Schema s);
std::vector<std::string> column_names(Schema s);
// Both column sets with units and meanings, for --help.
std::string describe_columns();

// The 21 labels (docs/architecture.md): hover, then rotor 1..4 x {stabilize, abrupt,
// destabilize, loss signal, failure}, spelled as dynamics::label_name() does.
const std::vector<std::string>& all_labels();

struct Options {
  std::string in;                   // recording, opened read-only
  std::string out;                  // written as out + ".tmp", renamed to out at the end
  Format format = Format::kCsv;
  Schema schema = Schema::kPaper;
  std::vector<std::uint32_t> flights;  // empty: every flight
  // Decimation, per flight, at most one of the two (both 0: every sample):
  //  - rate_hz: the flight's first sample, then the first sample at or after
  //    each further 1/rate_hz of its stamps (first stamp + k/rate_hz);
  //  - rows_per_flight: N of the flight's samples spread evenly over them,
  //    samples floor(k * n / N) for k = 0 .. N-1 (every sample when n <= N).
  // An ARFF file says in its header what was kept.
  double rate_hz = 0;
  std::uint64_t rows_per_flight = 0;
  // Columns of the schema left out of the file (e.g. flight and time, from
  // which a classifier could learn the label instead of from the sensors);
  // a name the schema lacks is refused. visit_rows() ignores it.
  std::vector<std::string> drop;
  std::function<bool()> stop;       // polled every few thousand rows; true aborts the export
};

struct Stats {
  std::uint64_t rows = 0;
  std::uint64_t flights = 0;
  std::uint64_t duplicates = 0;     // IMU rows skipped because (flight, seq) repeated
  std::uint64_t decimated = 0;      // IMU rows left out by rate_hz / rows_per_flight
  bool indexed = true;              // false: the recording has no indices (never closed): slower
  double seconds = 0;               // wall time of the export
};

// Writes the export. Throws std::runtime_error naming the file and what went
// wrong: not a recording, no IMU rows (for the chosen flights), a flight without
// IMU rows, unwritable output, a label outside the 21, a stop request, both
// decimations, a dropped column the schema lacks or every column dropped. On any
// error the output file is left as it was and no .tmp remains.
Stats export_recording(const Options& options);

// The same rows as numbers, for tools that learn from them (rotorguard-train's
// row-level mode): values[i] is column i of o.schema (NaN where the file would
// be empty or `?`, and for text columns), label the row's 21-label name (empty
// without ground truth). o.out and o.format are not used; nothing is written.
struct NumericRow {
  std::int64_t flight = 0;
  std::int64_t stamp_ns = 0;
  const double* values = nullptr;
  std::size_t size = 0;
  std::string_view label;
};
using RowVisitor = std::function<void(const NumericRow&)>;
Stats visit_rows(const Options& o, const RowVisitor& visit);

// Value formatting shared by the writers (exposed for the tests).
// Shortest text that reads back to the same double (std::to_chars).
std::string format_number(double v);
// A CSV field per RFC 4180: quoted (quotes doubled) if it holds , " CR or LF.
std::string csv_field(const std::string& s);
// An ARFF value or name as WEKA's Utils.quote() writes it: backslash escapes for
// \ ' " % tab CR LF, single quotes around it if it had any of those or holds a
// space , { } or is empty or "?".
std::string arff_quote(const std::string& s);

}  // namespace rotorguard::exporter
