// rotorguard-export --in REC.sqlite --out FILE: a recording as CSV or ARFF, one
// row per IMU sample (exporter.hpp).
#include <spdlog/spdlog.h>

#include "export/exporter.hpp"
#include "export/ulog_export.hpp"
#include "util/app.hpp"
#include "config/print_schema.hpp"

namespace {

constexpr const char* kFormats = R"(
Formats:
  csv   RFC 4180: a header row of the column names, CRLF line ends, fields quoted
        ("" for a quote) only when they hold a comma, a quote, CR or LF (the labels'
        spaces are not quoted); a missing value is an empty field.
  arff  WEKA ARFF: @relation rotorguard-<schema>, one @attribute per column (numeric;
        nominal with every value for rotors_condition/label, condition, phase,
        outcome; string for gains), @data; values and names quoted as WEKA's
        Utils.quote() does ('rotor 2 failure'); a missing value is ?.
  ulog  PX4 ULog, one file per flight (OUT is that file when one flight is
        exported, else a directory of flight-<id>.ulg), for Flight Review,
        PlotJuggler and rotorguard-import: sensor_combined (the IMU),
        actuator_motors (the motor commands, 0-1), rotorguard_truth (each
        sample's ground truth, every rotor's condition and effectiveness)
        and rotorguard_detection (the recorded detections); --schema and
        decimation do not apply.
  Numbers are the shortest text that reads back to the same double; ids, seq,
  stamps and rotor are integers. NaN and infinities are written as missing.

The recording is opened read-only. The output is written to FILE.tmp and renamed
to FILE when complete (an existing FILE is replaced); on any error FILE is left as
it was and no FILE.tmp remains.

Exit status: 0 exported; 1 error (message names the file): not a recording, no
IMU rows, unwritable output, interrupted; CLI11's codes for a bad command line.
)";

}  // namespace

int main(int argc, char** argv) {
  namespace util = rotorguard::util;
  namespace ex = rotorguard::exporter;

  CLI::App app{"Exports a rotorguard recording as one table with a row per IMU sample, ordered by flight then "
               "seq: the paper's 26 columns or every recorded column, as CSV or WEKA ARFF; or each flight as a PX4 "
               "ULog (--format ulog).",
               "rotorguard-export"};
  app.footer(ex::describe_columns() + kFormats);
  util::CommonOptions common;
  util::add_common_options(app, common);
  ex::Options options;
  std::string format = "csv", schema = "paper";
  app.add_option("--in", options.in, "Recording (SQLite, from rotorguard-recorder)")
      ->required()
      ->type_name("REC.sqlite");
  app.add_option("--out", options.out, "Output file")->required()->type_name("FILE");
  app.add_option("--format", format, "Output format: csv, arff or ulog (PX4's log format, one file per flight)")
      ->check(CLI::IsMember({"csv", "arff", "ulog"}))
      ->capture_default_str();
  app.add_option("--schema", schema, "Column set: paper (the paper's 26 columns) or full (everything)")
      ->check(CLI::IsMember({"paper", "full"}))
      ->capture_default_str();
  app.add_option("--flights", options.flights, "Only these flights (vehicle ids), e.g. --flights 1,3; default all")
      ->delimiter(',')
      ->type_name("ID,...");
  auto* rate = app.add_option("--rate", options.rate_hz,
                              "Decimate: per flight its first sample, then the first at or after each further 1/HZ s "
                              "(an ARFF header says so)")
                   ->check(CLI::PositiveNumber)
                   ->type_name("HZ");
  app.add_option("--rows-per-flight", options.rows_per_flight,
                 "Decimate: N samples per flight, spread evenly over its samples (all of a flight with fewer); the "
                 "paper's data set is about 30 rows per flight")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1} << 31))
      ->type_name("N")
      ->excludes(rate);
  app.add_option("--drop", options.drop,
                 "Leave these columns out, e.g. --drop flight,time so that a classifier cannot learn the label from "
                 "the flight number or the time of the onset")
      ->delimiter(',')
      ->type_name("COL,...");

  rotorguard::config::add_print_schema(app, "rotorguard-export", {});

  return util::run_main(app, argc, argv, [&]() -> int {
    util::init_logging("export", common.log_level);
    util::install_stop_signals();
    if (format == "ulog") {
      if (options.rate_hz > 0 || options.rows_per_flight > 0 || !options.drop.empty()) {
        throw std::runtime_error("--format ulog writes every sample of every topic: no --rate, --rows-per-flight or --drop");
      }
      const ex::UlogExportStats u = ex::export_ulog(options.in, options.out, options.flights);
      spdlog::info("exported {} flight(s) of {} to {} as ULog: {} IMU samples, {} motor commands, {} detections, {} "
                   "flight-phase changes, {} bytes in {:.2f} s",
                   u.files.size(), options.in, options.out, u.imu, u.commands, u.detections, u.phases, u.bytes,
                   u.seconds);
      return 0;
    }
    options.format = ex::parse_format(format);
    options.schema = ex::parse_schema(schema);
    options.stop = [] { return util::stop_requested(); };
    const ex::Stats s = ex::export_recording(options);
    if (!s.indexed) {
      spdlog::warn("{}: the recording has no indices (the recorder did not close it); it was sorted on the fly",
                   options.in);
    }
    if (s.duplicates) spdlog::warn("{}: skipped {} repeated IMU rows (same flight and seq)", options.in, s.duplicates);
    if (s.decimated) spdlog::info("decimated: left out {} of {} IMU samples", s.decimated, s.decimated + s.rows);
    spdlog::info("exported {} rows of {} flight(s) from {} to {} ({} {}) in {:.2f} s ({:.0f} rows/s)", s.rows,
                 s.flights, options.in, options.out, format, schema, s.seconds,
                 s.seconds > 0 ? static_cast<double>(s.rows) / s.seconds : 0.0);
    return 0;
  });
}
