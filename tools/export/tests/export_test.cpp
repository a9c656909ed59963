// The export library on the hand-made recording (test_recording.hpp): column
// sets, values against hand-computed ones, the joins' boundaries, errors.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "export/exporter.hpp"
#include "process.hpp"
#include "test_recording.hpp"

namespace rotorguard::exporter::testing {
namespace {

using rotorguard::testing::TempDir;

// docs/architecture.md's dataset columns, in its order: a contract with the paper's tools.
const std::vector<std::string> kPaperColumns = {
    "flight", "time", "wind_speed", "wind_angle", "battery_voltage", "battery_current", "position_x", "position_y",
    "position_z", "phi", "theta", "psi", "orientation_w", "u", "v", "w", "p", "q", "r", "linear_acceleration_x",
    "linear_acceleration_y", "linear_acceleration_z", "speed", "payload", "altitude", "rotors_condition"};

// The full schema as exporter.hpp / --help document it.
const std::vector<std::string> kFullColumns = {
    "flight", "seq", "stamp_ns", "time", "gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z",
    "state_stamp_ns", "position_n", "position_e", "position_d", "velocity_n", "velocity_e", "velocity_d", "qw", "qx",
    "qy", "qz", "rate_p", "rate_q", "rate_r", "rotor_speed_1", "rotor_speed_2", "rotor_speed_3", "rotor_speed_4",
    "phase", "battery_voltage", "battery_current", "wind_n", "wind_e", "wind_d", "command_stamp_ns", "u1", "u2", "u3",
    "u4", "condition", "rotor", "severity", "label", "wind_speed", "wind_direction", "turbulence_w20", "payload",
    "gains", "outcome"};

// Expects export_recording(o) to fail with a message that holds `needle`.
void expect_error(const Options& o, const std::string& needle) {
  try {
    export_recording(o);
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << "expected '" << needle << "' in: " << e.what();
    return;
  }
  ADD_FAILURE() << "exported " << o.in << " to " << o.out << " without an error; expected " << needle;
}

class Export : public ::testing::Test {
 protected:
  void SetUp() override { rec_ = make_recording(dir_.path("run.sqlite")); }

  Options options(Schema schema, std::vector<std::uint32_t> flights = {}) const {
    Options o;
    o.in = rec_;
    o.out = dir_.path(std::string(schema_name(schema)) + ".csv");
    o.schema = schema;
    o.flights = std::move(flights);
    return o;
  }
  Table run(Schema schema, std::vector<std::uint32_t> flights = {}) {
    const Options o = options(schema, std::move(flights));
    stats_ = export_recording(o);
    return read_csv(o.out);
  }

  // The row of (flight, seq): seqs run from 0 without gaps in this recording.
  static const std::vector<std::string>& row(const Table& t, int flight, int seq) {
    const std::size_t f = t.col("flight");
    for (std::size_t i = 0; i < t.rows.size(); ++i) {
      if (t.rows[i][f] == std::to_string(flight)) return t.rows.at(i + seq);
    }
    throw std::runtime_error("no row of flight " + std::to_string(flight));
  }

  TempDir dir_;
  std::string rec_;
  Stats stats_;
};

double num(const Table& t, const std::vector<std::string>& r, const std::string& col) { return to_double(r[t.col(col)]); }
const std::string& str(const Table& t, const std::vector<std::string>& r, const std::string& col) {
  return r[t.col(col)];
}

TEST(ExportColumns, PaperIsTheDesignList) { EXPECT_EQ(column_names(Schema::kPaper), kPaperColumns); }

TEST(ExportColumns, FullIsAsDocumented) { EXPECT_EQ(column_names(Schema::kFull), kFullColumns); }

TEST(ExportColumns, HelpNamesEveryColumnWithItsUnit) {
  const std::string help = describe_columns();
  for (Schema s : {Schema::kPaper, Schema::kFull}) {
    for (const Column& c : columns(s)) {
      // A line "  name [unit]  meaning", or "  name" alone when the meaning is the line above's.
      const std::string name = "\n  " + c.name + (c.unit.empty() ? "" : " [" + c.unit + "]");
      EXPECT_TRUE(help.find(name + " ") != std::string::npos || help.find(name + "\n") != std::string::npos) << name;
    }
  }
  EXPECT_NE(help.find("rotor 4 loss signal"), std::string::npos);
}

TEST(ExportColumns, TwentyOneLabels) {
  std::vector<std::string> expected{"hover"};
  for (const char* rotor : {"1", "2", "3", "4"}) {
    for (const char* c : {"stabilize", "abrupt", "destabilize", "loss signal", "failure"}) {
      expected.push_back(std::string("rotor ") + rotor + " " + c);
    }
  }
  EXPECT_EQ(all_labels(), expected);
}

TEST_F(Export, HeadersAreTheColumnLists) {
  EXPECT_EQ(run(Schema::kPaper).header, kPaperColumns);
  EXPECT_EQ(run(Schema::kFull).header, kFullColumns);
}

TEST_F(Export, OneRowPerImuSampleByFlightThenSeq) {
  const Table t = run(Schema::kFull);
  ASSERT_EQ(t.rows.size(), 26u);
  EXPECT_EQ(stats_.rows, 26u);
  EXPECT_EQ(stats_.flights, 2u);
  EXPECT_TRUE(stats_.indexed);
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const bool first = i < 20;
    EXPECT_EQ(t.rows[i][t.col("flight")], first ? "1" : "2");
    EXPECT_EQ(t.rows[i][t.col("seq")], std::to_string(first ? i : i - 20));
  }
}

TEST_F(Export, PaperValuesAreTheHandComputedOnes) {
  const Table t = run(Schema::kPaper);
  const double th = deg(10), ps = deg(30), ph = deg(20);
  {
    // seq 0 at 2 ms: the state at t = 0 (attitude A, velocity NED (3, 0, -1)).
    const auto& r = row(t, 1, 0);
    EXPECT_EQ(str(t, r, "time"), "0.002");
    EXPECT_DOUBLE_EQ(num(t, r, "wind_speed"), 2.0);
    EXPECT_DOUBLE_EQ(num(t, r, "wind_angle"), 0.25);
    EXPECT_DOUBLE_EQ(num(t, r, "battery_voltage"), 12.6);
    EXPECT_DOUBLE_EQ(num(t, r, "battery_current"), 10.0);
    EXPECT_DOUBLE_EQ(num(t, r, "position_x"), 0.0);
    EXPECT_DOUBLE_EQ(num(t, r, "position_z"), -10.0);
    EXPECT_NEAR(num(t, r, "phi"), 0.0, 1e-12);
    EXPECT_NEAR(num(t, r, "theta"), th, 1e-12);
    EXPECT_NEAR(num(t, r, "psi"), ps, 1e-12);
    EXPECT_NEAR(num(t, r, "orientation_w"), std::cos(ps / 2) * std::cos(th / 2), 1e-15);
    // R^T v = Ry(theta)^T Rz(psi)^T (3, 0, -1).
    EXPECT_NEAR(num(t, r, "u"), 3 * std::cos(th) * std::cos(ps) + std::sin(th), 1e-12);
    EXPECT_NEAR(num(t, r, "v"), -1.5, 1e-12);
    EXPECT_NEAR(num(t, r, "w"), 3 * std::sin(th) * std::cos(ps) - std::cos(th), 1e-12);
    EXPECT_NEAR(num(t, r, "speed"), std::sqrt(10.0), 1e-12);
    EXPECT_DOUBLE_EQ(num(t, r, "altitude"), 10.0);
    EXPECT_DOUBLE_EQ(num(t, r, "p"), 0.0);
    EXPECT_DOUBLE_EQ(num(t, r, "r"), 0.5);
    EXPECT_DOUBLE_EQ(num(t, r, "linear_acceleration_y"), -0.2);
    EXPECT_DOUBLE_EQ(num(t, r, "linear_acceleration_z"), -9.81);
    EXPECT_DOUBLE_EQ(num(t, r, "payload"), 0.5);
    EXPECT_EQ(str(t, r, "rotors_condition"), "hover");
  }
  {
    // seq 3 at 8 ms: state 2, taken at the sample's own stamp (<=).
    const auto& r = row(t, 1, 3);
    EXPECT_DOUBLE_EQ(num(t, r, "altitude"), 12.0);
    EXPECT_DOUBLE_EQ(num(t, r, "position_y"), -0.4);
    EXPECT_DOUBLE_EQ(num(t, r, "q"), -0.006);
  }
  // seq 8 (state 4) still has attitude A; seq 9 (state 5) attitude B: roll 20 deg, v NED (0, 1, 0).
  EXPECT_NEAR(num(t, row(t, 1, 8), "psi"), ps, 1e-12);
  {
    const auto& r = row(t, 1, 9);
    EXPECT_NEAR(num(t, r, "phi"), ph, 1e-12);
    EXPECT_NEAR(num(t, r, "theta"), 0.0, 1e-12);
    EXPECT_NEAR(num(t, r, "psi"), 0.0, 1e-12);
    EXPECT_NEAR(num(t, r, "u"), 0.0, 1e-12);
    EXPECT_NEAR(num(t, r, "v"), std::cos(ph), 1e-12);
    EXPECT_NEAR(num(t, r, "w"), -std::sin(ph), 1e-12);
    EXPECT_DOUBLE_EQ(num(t, r, "speed"), 1.0);
    EXPECT_DOUBLE_EQ(num(t, r, "altitude"), 15.0);
  }
  // The wind change at 12 ms acts from the step that starts at 12 ms, as the
  // plant applies it: seq 5 (stamp 12 ms) ends the step before; seq 6 (14 ms) is
  // the first sample in the new wind.
  EXPECT_DOUBLE_EQ(num(t, row(t, 1, 4), "wind_speed"), 2.0);
  EXPECT_DOUBLE_EQ(num(t, row(t, 1, 5), "wind_speed"), 2.0);
  EXPECT_DOUBLE_EQ(num(t, row(t, 1, 6), "wind_speed"), 5.0);
  EXPECT_DOUBLE_EQ(num(t, row(t, 1, 6), "wind_angle"), 3.0);
  EXPECT_DOUBLE_EQ(num(t, row(t, 1, 19), "wind_speed"), 5.0);
  // The label changes at seq 7.
  EXPECT_EQ(str(t, row(t, 1, 6), "rotors_condition"), "hover");
  EXPECT_EQ(str(t, row(t, 1, 7), "rotors_condition"), "rotor 2 failure");
  EXPECT_EQ(str(t, row(t, 1, 19), "rotors_condition"), "rotor 2 failure");
  // Flight 2: no FlightInfo, no state before 8 ms.
  for (int seq = 0; seq < 3; ++seq) {
    const auto& r = row(t, 2, seq);
    for (const char* c : {"battery_voltage", "position_x", "phi", "orientation_w", "u", "speed", "altitude",
                          "payload", "wind_speed", "wind_angle"}) {
      EXPECT_EQ(str(t, r, c), "") << c << " seq " << seq;
    }
    EXPECT_EQ(str(t, r, "rotors_condition"), "rotor 3 loss signal");
    EXPECT_DOUBLE_EQ(num(t, r, "r"), 0.5);
  }
  EXPECT_DOUBLE_EQ(num(t, row(t, 2, 3), "altitude"), 2.0);
  EXPECT_DOUBLE_EQ(num(t, row(t, 2, 3), "speed"), 0.0);
}

TEST_F(Export, FullJoinsStateCommandGainsAndLabels) {
  const Table t = run(Schema::kFull);
  {
    const auto& r = row(t, 1, 0);
    EXPECT_EQ(str(t, r, "stamp_ns"), "2000000");
    EXPECT_EQ(str(t, r, "state_stamp_ns"), "0");
    EXPECT_EQ(str(t, r, "command_stamp_ns"), "0");
    EXPECT_DOUBLE_EQ(num(t, r, "u1"), 0.1);
    EXPECT_DOUBLE_EQ(num(t, r, "velocity_n"), 3.0);
    EXPECT_DOUBLE_EQ(num(t, r, "rotor_speed_4"), 403.0);
    EXPECT_EQ(str(t, r, "phase"), "airborne");
    EXPECT_EQ(str(t, r, "condition"), "hover");
    EXPECT_EQ(str(t, r, "rotor"), "0");
    EXPECT_EQ(str(t, r, "label"), "hover");
    EXPECT_DOUBLE_EQ(num(t, r, "turbulence_w20"), 1.5);
    EXPECT_EQ(str(t, r, "gains"), "");
    EXPECT_EQ(str(t, r, "outcome"), "finished");
  }
  {
    const auto& r = row(t, 1, 1);  // 4 ms: state 1, the command stamped 4 ms (step 2)
    EXPECT_EQ(str(t, r, "state_stamp_ns"), "4000000");
    EXPECT_DOUBLE_EQ(num(t, r, "u1"), 0.2);
    EXPECT_DOUBLE_EQ(num(t, r, "rate_r"), 0.03);
    EXPECT_DOUBLE_EQ(num(t, r, "wind_d"), 3.0);
  }
  EXPECT_DOUBLE_EQ(num(t, row(t, 1, 5), "turbulence_w20"), 1.5);
  EXPECT_EQ(str(t, row(t, 1, 6), "turbulence_w20"), "0");
  // The switch at 16 ms: the controller uses it from the state of 16 ms on, for
  // the step after it (seq 8, 18 ms, onwards).
  EXPECT_EQ(str(t, row(t, 1, 7), "gains"), "");
  EXPECT_EQ(str(t, row(t, 1, 8), "gains"), "paper table2");
  {
    const auto& r = row(t, 1, 7);
    EXPECT_EQ(str(t, r, "condition"), "failure");
    EXPECT_EQ(str(t, r, "rotor"), "2");
    EXPECT_EQ(str(t, r, "severity"), "1");
    EXPECT_EQ(str(t, r, "label"), "rotor 2 failure");
  }
  for (int seq = 0; seq < 3; ++seq) {
    const auto& r = row(t, 2, seq);
    for (const char* c : {"state_stamp_ns", "phase", "qw", "command_stamp_ns", "u1", "u4", "payload"}) {
      EXPECT_EQ(str(t, r, c), "") << c << " seq " << seq;
    }
    EXPECT_EQ(str(t, r, "gains"), kOddGains);
    EXPECT_EQ(str(t, r, "condition"), "loss_signal");
    EXPECT_EQ(str(t, r, "severity"), "0.3");
    EXPECT_EQ(str(t, r, "outcome"), "crashed");
  }
  EXPECT_EQ(str(t, row(t, 2, 3), "command_stamp_ns"), "8000000");
  EXPECT_DOUBLE_EQ(num(t, row(t, 2, 3), "u1"), 0.3);
}

TEST_F(Export, FlightsPicksFlights) {
  const Table t = run(Schema::kPaper, {2});
  ASSERT_EQ(t.rows.size(), 6u);
  for (const auto& r : t.rows) EXPECT_EQ(r[0], "2");
  expect_error(options(Schema::kPaper, {1, 3}), rec_ + ": flight 3 has no IMU rows (flights with IMU rows: 1, 2)");
}

// Flight 1: 20 samples, seq 0..19 every 2 ms from 2 ms; flight 2: 6 samples.
TEST_F(Export, RowsPerFlightKeepsSamplesSpreadEvenly) {
  Options o = options(Schema::kFull);
  o.rows_per_flight = 4;
  stats_ = export_recording(o);
  const Table t = read_csv(o.out);
  // floor(k * 20 / 4) = 0, 5, 10, 15 of flight 1; floor(k * 6 / 4) = 0, 1, 3, 4 of flight 2.
  std::vector<std::string> kept;
  for (const auto& r : t.rows) kept.push_back(r[t.col("flight")] + ":" + r[t.col("seq")]);
  EXPECT_EQ(kept, (std::vector<std::string>{"1:0", "1:5", "1:10", "1:15", "2:0", "2:1", "2:3", "2:4"}));
  EXPECT_EQ(stats_.rows, 8u);
  EXPECT_EQ(stats_.decimated, 18u);
  // A kept row is the same row as without decimation (its joins advanced past the rows left out).
  const Table all = run(Schema::kFull);
  EXPECT_EQ(t.rows[2], row(all, 1, 10));
  // More rows asked than a flight has: all of them.
  o.rows_per_flight = 50;
  stats_ = export_recording(o);
  EXPECT_EQ(read_csv(o.out).rows.size(), 26u);
  EXPECT_EQ(stats_.decimated, 0u);
}

TEST_F(Export, RateKeepsTheFirstSampleAtOrAfterEachPeriod) {
  Options o = options(Schema::kFull, {1});
  o.rate_hz = 125;  // every 8 ms from the first stamp (2 ms): 2, 10, 18, ... ms = seq 0, 4, 8, ...
  stats_ = export_recording(o);
  const Table t = read_csv(o.out);
  std::vector<std::string> seqs;
  for (const auto& r : t.rows) seqs.push_back(r[t.col("seq")]);
  EXPECT_EQ(seqs, (std::vector<std::string>{"0", "4", "8", "12", "16"}));
  o.rate_hz = 300;  // 3.33 ms: 2, 5.33, 8.67, 12, ... ms: the first sample at or after each (2, 6, 10, 12, ...)
  export_recording(o);
  seqs.clear();
  for (const auto& r : read_csv(o.out).rows) seqs.push_back(r[t.col("seq")]);
  ASSERT_GE(seqs.size(), 5u);
  EXPECT_EQ(std::vector<std::string>(seqs.begin(), seqs.begin() + 5),
            (std::vector<std::string>{"0", "2", "4", "5", "7"}));
  o.rows_per_flight = 3;
  expect_error(o, "decimate by --rate or by --rows-per-flight, not both");
}

TEST_F(Export, DropLeavesColumnsOutAndTheArffHeaderSaysWhat) {
  Options o = options(Schema::kPaper);
  o.drop = {"flight", "time"};
  o.rows_per_flight = 30;
  o.format = Format::kArff;
  o.out = dir_.path("paper.arff");
  export_recording(o);
  const std::string arff = slurp(o.out);
  EXPECT_EQ(arff.find("@attribute flight "), std::string::npos) << arff;
  EXPECT_EQ(arff.find("@attribute time "), std::string::npos) << arff;
  EXPECT_NE(arff.find("@attribute wind_speed numeric"), std::string::npos) << arff;
  EXPECT_NE(arff.find("% Left out: flight, time (--drop)."), std::string::npos) << arff;
  EXPECT_NE(arff.find("% Decimated: per flight 30 IMU samples spread evenly"), std::string::npos) << arff;
  // 24 values per data row.
  const std::string data = arff.substr(arff.find("@data\n") + 6);
  const std::string first = data.substr(0, data.find('\n'));
  EXPECT_EQ(std::count(first.begin(), first.end(), ','), 23) << first;
  o.format = Format::kCsv;
  o.out = dir_.path("paper.csv");
  export_recording(o);
  const Table t = read_csv(o.out);
  std::vector<std::string> expected = kPaperColumns;
  expected.erase(expected.begin(), expected.begin() + 2);
  EXPECT_EQ(t.header, expected);
  o.drop = {"flight", "seq"};
  expect_error(o, "cannot leave out column 'seq': --schema paper has no such column");
}

TEST_F(Export, LeavesTheRecordingAsItWas) {
  const std::string before = slurp(rec_);
  run(Schema::kFull);
  EXPECT_EQ(slurp(rec_), before);
}

TEST_F(Export, RefusesToWriteOverTheRecording) {
  Options o;
  o.in = rec_;
  o.out = rec_;
  EXPECT_THROW(export_recording(o), std::runtime_error);
  EXPECT_TRUE(std::filesystem::exists(rec_));
  EXPECT_NO_THROW(recording::open_recording(rec_));
}

TEST(ExportErrors, MissingOrInvalidRecordingIsNamed) {
  TempDir dir;
  Options o;
  o.in = dir.path("nope.sqlite");
  o.out = dir.path("out.csv");
  expect_error(o, o.in);
  o.in = dir.file("text.sqlite", "not sqlite at all\n");
  expect_error(o, o.in + ": not a rotorguard recording");
  EXPECT_FALSE(std::filesystem::exists(o.out));
}

TEST(ExportErrors, NoImuRowsIsSaidAndNothingIsWritten) {
  TempDir dir;
  { recording::RecordingWriter w(dir.path("empty.sqlite")); }
  Options o;
  o.in = dir.path("empty.sqlite");
  o.out = dir.file("out.csv", "an older export\n");
  expect_error(o, o.in + ": no IMU rows");
  EXPECT_EQ(slurp(o.out), "an older export\n");
  EXPECT_FALSE(std::filesystem::exists(o.out + ".tmp"));
}

TEST(ExportErrors, UnwritableOutputIsNamed) {
  TempDir dir;
  Options o;
  o.in = make_recording(dir.path("run.sqlite"));
  o.out = dir.path("no/such/dir/out.csv");
  expect_error(o, "cannot write '" + o.out + "'");
  o.out = dir.dir();
  EXPECT_THROW(export_recording(o), std::runtime_error);
}

TEST(ExportErrors, AStopRequestLeavesNoFile) {
  TempDir dir;
  Options o;
  o.in = make_recording(dir.path("run.sqlite"));
  o.out = dir.path("out.csv");
  o.stop = [] { return true; };
  expect_error(o, "interrupted");
  EXPECT_FALSE(std::filesystem::exists(o.out));
  EXPECT_FALSE(std::filesystem::exists(o.out + ".tmp"));
}

TEST(ExportErrors, ALabelOutsideTheTwentyOneIsRefused) {
  TempDir dir;
  const std::string path = dir.path("bad.sqlite");
  {
    recording::RecordingWriter w(path);
    rotorguard::RecordBatch b;
    add_step(b, 1, 1, true, false);
    b.truth()[1].condition(rotorguard::CONDITION_ABRUPT);
    b.truth()[1].rotor(7);
    w.add(b);
  }
  Options o;
  o.in = path;
  o.out = dir.path("out.arff");
  expect_error(o, "flight 1 seq 1: condition abrupt on rotor 7");
  EXPECT_FALSE(std::filesystem::exists(o.out));
  EXPECT_FALSE(std::filesystem::exists(o.out + ".tmp"));
}

TEST(ExportFormat, NumbersReadBackExactly) {
  for (double v : {0.0, -0.0, 0.1, 1.0 / 3.0, -9.81, 1e-300, 6.02214076e23, 12.599999999999998, 0.002,
                   std::nextafter(1.0, 2.0)}) {
    const std::string s = format_number(v);
    EXPECT_EQ(to_double(s), v) << s;
    EXPECT_EQ(std::signbit(to_double(s)), std::signbit(v)) << s;
  }
  EXPECT_EQ(format_number(0.002), "0.002");
  EXPECT_EQ(format_number(5.0), "5");
}

TEST(ExportFormat, CsvQuotesOnlyWhatNeedsIt) {
  const std::pair<const char*, const char*> cases[] = {
      {"rotor 2 failure", "rotor 2 failure"}, {"a,b", "\"a,b\""}, {"say \"hi\"", "\"say \"\"hi\"\"\""},
      {"two\nlines", "\"two\nlines\""}, {"", ""}};
  for (const auto& [in, out] : cases) EXPECT_EQ(csv_field(in), out) << in;
}

TEST(ExportFormat, ArffQuotesAsWekaDoes) {
  const std::pair<const char*, const char*> cases[] = {
      {"hover", "hover"}, {"rotor 2 failure", "'rotor 2 failure'"}, {"loss_signal", "loss_signal"}, {"", "''"},
      {"?", "'?'"}, {"{x}", "'{x}'"}, {kOddGains, "'it\\'s, \\\"odd\\\" 100\\%'"}, {"a\\b\tc", "'a\\\\b\\tc'"}};
  for (const auto& [in, out] : cases) EXPECT_EQ(arff_quote(in), out) << in;
}

// A compact recording exports what its rows twin does: the same rows and
// labels, each number within the compact encoding's resolution of its column
// (2^-14 at the coarsest the export carries: specific force, battery, wind).
TEST(ExportEncodings, ACompactRecordingExportsItsRowsTwinsValues) {
  TempDir dir;
  for (const Schema schema : {Schema::kPaper, Schema::kFull}) {
    Options rows, compact;
    rows.in = make_recording(dir.path(std::string("rows-") + schema_name(schema) + ".sqlite"), recording::Encoding::kRows);
    compact.in =
        make_recording(dir.path(std::string("compact-") + schema_name(schema) + ".sqlite"), recording::Encoding::kCompact);
    rows.schema = compact.schema = schema;
    rows.out = dir.path(std::string("rows-") + schema_name(schema) + ".csv");
    compact.out = dir.path(std::string("compact-") + schema_name(schema) + ".csv");
    export_recording(rows);
    export_recording(compact);
    const Table a = read_csv(rows.out), b = read_csv(compact.out);
    ASSERT_EQ(a.header, b.header);
    ASSERT_EQ(a.rows.size(), b.rows.size());
    ASSERT_GT(a.rows.size(), 10u);
    std::size_t differ = 0;
    for (std::size_t i = 0; i < a.rows.size(); ++i) {
      for (std::size_t k = 0; k < a.header.size(); ++k) {
        const std::string &x = a.rows[i][k], &y = b.rows[i][k];
        if (x == y) continue;
        ++differ;
        EXPECT_NEAR(to_double(x), to_double(y), std::ldexp(1.0, -15))
            << schema_name(schema) << " row " << i << " column " << a.header[k];
      }
    }
    EXPECT_GT(differ, 0u) << "the two encodings are not apart anywhere: is the compact one used?";
  }
}

}  // namespace
}  // namespace rotorguard::exporter::testing
