// Gains YAML: both shipped paper tables load with the paper's numbers; a bad key
// is reported as "file:line: key: what".
#include "control/gains.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

namespace rotorguard::control {
namespace {

const std::string kGainsDir = std::string(ROTORGUARD_CONFIG_DIR) + "/gains/";

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(Gains, Table1FileIsThePaperAndTheDefault) {
  const ControllerGains g = load_gains(kGainsDir + "paper_table1.yaml");
  const ControllerGains d;
  EXPECT_EQ(g.name, "paper_table1");
  EXPECT_DOUBLE_EQ(g.pitch_p, 8.5);   // Table 1 row 1
  EXPECT_DOUBLE_EQ(g.roll_p, 8.57);   // row 3
  EXPECT_DOUBLE_EQ(g.roll_rate.p, 0.04);
  EXPECT_DOUBLE_EQ(g.roll_rate.i, 0.04);
  EXPECT_DOUBLE_EQ(g.pitch_rate.p, 0.04);
  EXPECT_DOUBLE_EQ(g.pitch_rate.i, 0.04);
  EXPECT_DOUBLE_EQ(g.yaw.p, 4.28);
  EXPECT_DOUBLE_EQ(g.yaw.i, 4.28);
  EXPECT_DOUBLE_EQ(g.yaw.d, 4.28);
  EXPECT_TRUE(g.torque_unit_angular_accel.isApprox(Eigen::Vector3d(1000, 1000, 2.5)));
  // The file spells out the compiled-in defaults, key for key.
  EXPECT_DOUBLE_EQ(g.horizontal_velocity.d, d.horizontal_velocity.d);
  EXPECT_DOUBLE_EQ(g.vertical_velocity.i, d.vertical_velocity.i);
  EXPECT_DOUBLE_EQ(g.max_tilt, d.max_tilt);
  EXPECT_DOUBLE_EQ(g.thrust_max, d.thrust_max);
  EXPECT_DOUBLE_EQ(g.yaw.integrator_limit, d.yaw.integrator_limit);
}

TEST(Gains, Table2FileIsThePaperAfterFault) {
  const ControllerGains g = load_gains(kGainsDir + "paper_table2.yaml");
  EXPECT_EQ(g.name, "paper_table2");
  EXPECT_DOUBLE_EQ(g.pitch_p, 13.98);       // Table 2 row 1
  EXPECT_DOUBLE_EQ(g.pitch_rate.p, 0.04);   // row 2: garbled Kp cell, Table 1 kept
  EXPECT_DOUBLE_EQ(g.pitch_rate.i, 0.05);
  EXPECT_DOUBLE_EQ(g.roll_p, 13.87);        // row 3
  EXPECT_DOUBLE_EQ(g.roll_rate.p, 0.52);    // row 4
  EXPECT_DOUBLE_EQ(g.roll_rate.i, 0.03);
  EXPECT_DOUBLE_EQ(g.yaw.p, 2.56);          // row 5
  EXPECT_DOUBLE_EQ(g.yaw.i, 0.06);
  EXPECT_DOUBLE_EQ(g.yaw.d, 6.9);
}

TEST(Gains, OmittedKeysTakeTable1Defaults) {
  const ControllerGains g = load_gains(write_temp("gains_partial.yaml", "name: partial\nyaw:\n  p: 2.0\n"));
  EXPECT_EQ(g.name, "partial");
  EXPECT_DOUBLE_EQ(g.yaw.p, 2.0);
  EXPECT_DOUBLE_EQ(g.yaw.i, 4.28);
  EXPECT_DOUBLE_EQ(g.roll_p, 8.57);
}

TEST(Gains, UnknownKeyReportsFileAndLine) {
  const std::string path = write_temp("gains_bad_key.yaml",
                                      "name: bad\n"
                                      "attitude:\n"
                                      "  roll_p: 8.57\n"
                                      "  roll_kp: 9.0\n");  // line 4: not a key
  try {
    (void)load_gains(path);
    FAIL() << "expected a ConfigError";
  } catch (const config::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path + ":4:"), std::string::npos) << what;
    EXPECT_NE(what.find("roll_kp"), std::string::npos) << what;
    EXPECT_EQ(e.line(), 4);
  }
}

TEST(Gains, OutOfRangeAndCrossKeyErrors) {
  EXPECT_THROW((void)load_gains(write_temp("gains_neg.yaml", "rate:\n  roll:\n    p: -0.04\n")),
               config::ConfigError);
  EXPECT_THROW((void)load_gains(write_temp("gains_thr.yaml", "limits:\n  thrust_min: 0.8\n  thrust_max: 0.5\n")),
               config::ConfigError);
  EXPECT_THROW((void)load_gains(kGainsDir + "no_such_file.yaml"), config::ConfigError);
}

TEST(Gains, SchemaDescribesEveryKey) {
  const std::string table = gains_schema().describe();
  for (const char* key : {"roll_p", "pitch_p", "integrator_limit", "torque_unit_angular_accel", "max_tilt",
                          "thrust_min", "vertical_velocity"}) {
    EXPECT_NE(table.find(key), std::string::npos) << key;
  }
}

}  // namespace
}  // namespace rotorguard::control
