// The rotorguard-export binary end to end, and its errors.
#include <gtest/gtest.h>

#include <filesystem>

#include "export/exporter.hpp"
#include "process.hpp"
#include "test_recording.hpp"

namespace rotorguard::exporter::testing {
namespace {

using rotorguard::testing::ExitStatus;
using rotorguard::testing::TempDir;

ExitStatus run_export(const TempDir& dir, std::vector<std::string> args, std::string* log) {
  return rotorguard::testing::run_tool(dir, "rotorguard-export", std::move(args), log);
}

TEST(ExportBinary, RunsEndToEnd) {
  TempDir dir;
  const std::string rec = make_recording(dir.path("run.sqlite"));
  std::string log;
  const std::string arff = dir.path("run.arff");
  ExitStatus st = run_export(dir, {"--in", rec, "--format", "arff", "--schema", "full", "--out", arff}, &log);
  ASSERT_FALSE(st.timed_out);
  EXPECT_EQ(st.code, 0) << log;
  EXPECT_NE(log.find("exported 26 rows of 2 flight(s)"), std::string::npos) << log;
  EXPECT_FALSE(std::filesystem::exists(arff + ".tmp"));
  // The binary writes what the library writes.
  Options o;
  o.in = rec;
  o.out = dir.path("lib.arff");
  o.format = Format::kArff;
  o.schema = Schema::kFull;
  export_recording(o);
  EXPECT_EQ(slurp(arff), slurp(o.out));

  const std::string csv = dir.path("run.csv");
  st = run_export(dir, {"--in", rec, "--out", csv, "--flights", "1"}, &log);
  EXPECT_EQ(st.code, 0) << log;
  const Table t = read_csv(csv);
  EXPECT_EQ(t.header, column_names(Schema::kPaper));
  EXPECT_EQ(t.rows.size(), 20u);
}

TEST(ExportBinary, BadInputIsNamedAndFails) {
  TempDir dir;
  std::string log;
  const std::string missing = dir.path("nope.sqlite");
  ExitStatus st = run_export(dir, {"--in", missing, "--out", dir.path("x.csv")}, &log);
  ASSERT_FALSE(st.timed_out);
  EXPECT_NE(st.code, 0) << log;
  EXPECT_NE(log.find(missing + ": no such recording"), std::string::npos) << log;
  EXPECT_FALSE(std::filesystem::exists(dir.path("x.csv")));

  const std::string text = dir.file("notes.sqlite", "hello\n");
  st = run_export(dir, {"--in", text, "--out", dir.path("x.csv")}, &log);
  EXPECT_NE(st.code, 0) << log;
  EXPECT_NE(log.find(text + ": not a rotorguard recording"), std::string::npos) << log;

  { recording::RecordingWriter w(dir.path("empty.sqlite")); }
  st = run_export(dir, {"--in", dir.path("empty.sqlite"), "--out", dir.path("x.csv")}, &log);
  EXPECT_NE(st.code, 0) << log;
  EXPECT_NE(log.find(dir.path("empty.sqlite") + ": no IMU rows"), std::string::npos) << log;
}

TEST(ExportBinary, BadCommandLineAndOutputAreRefused) {
  TempDir dir;
  const std::string rec = make_recording(dir.path("run.sqlite"));
  std::string log;
  ExitStatus st = run_export(dir, {"--in", rec, "--out", dir.path("x.xls"), "--format", "xls"}, &log);
  EXPECT_NE(st.code, 0) << log;
  EXPECT_NE(log.find("--format"), std::string::npos) << log;
  st = run_export(dir, {"--in", rec, "--out", dir.path("x.csv"), "--schema", "tiny"}, &log);
  EXPECT_NE(st.code, 0) << log;
  EXPECT_NE(log.find("--schema"), std::string::npos) << log;
  const std::string out = dir.path("missing/dir/x.csv");
  st = run_export(dir, {"--in", rec, "--out", out}, &log);
  EXPECT_EQ(st.code, 1) << log;
  EXPECT_NE(log.find("cannot write '" + out + "'"), std::string::npos) << log;
}

TEST(ExportBinary, HelpExplainsEveryColumnAndUnit) {
  TempDir dir;
  std::string log;
  const ExitStatus st = run_export(dir, {"--help"}, &log);
  EXPECT_EQ(st.code, 0) << log;
  for (Schema s : {Schema::kPaper, Schema::kFull}) {
    for (const Column& c : columns(s)) EXPECT_NE(log.find("  " + c.name), std::string::npos) << c.name;
  }
  for (const char* text : {"wind_angle [rad]", "linear_acceleration_z [m/s^2]", "RFC 4180", "ARFF", "FILE.tmp",
                           "--flights"}) {
    EXPECT_NE(log.find(text), std::string::npos) << text;
  }
}

}  // namespace
}  // namespace rotorguard::exporter::testing
