// Bad input never hangs: each case exits non-zero with a message that names the
// file, line and key (or the missing peer).
#include <gtest/gtest.h>

#include <filesystem>

#include <fstream>
#include <iterator>

#include "process.hpp"

namespace rotorguard::testing {
namespace {

ExitStatus run_cmd(const std::vector<std::string>& argv, const TempDir& dir, std::string* log) {
  Child c(argv, dir.path("out.log"));
  ExitStatus st = c.wait(std::chrono::seconds(30));
  *log = c.log();
  return st;
}

std::string plant_cfg(const std::string& extra) {
  return "clock: lockstep\nduration: 1.0\n" + extra + "vehicles:\n  - model: " + source("config/vehicles/iris.yaml") + "\n";
}

TEST(BadInput, UnknownKeyNamesFileLineAndKey) {
  TempDir dir;
  const std::string p = dir.file("plant.yaml", plant_cfg("colour: red\n"));
  std::string log;
  const ExitStatus st = run_cmd({bin("rotorguard-plant"), "--config", p, "--domain", "51"}, dir, &log);
  ASSERT_FALSE(st.timed_out);
  EXPECT_EQ(st.code, 1) << log;
  EXPECT_NE(log.find(p + ":3: colour: unknown key"), std::string::npos) << log;
}

TEST(BadInput, WrongTypeNamesFileLineAndKey) {
  TempDir dir;
  const std::string p = dir.file("plant.yaml", "clock: lockstep\nduration: soon\nvehicles:\n  - model: " +
                                                   source("config/vehicles/iris.yaml") + "\n");
  std::string log;
  const ExitStatus st = run_cmd({bin("rotorguard-plant"), "--config", p, "--domain", "51"}, dir, &log);
  ASSERT_FALSE(st.timed_out);
  EXPECT_EQ(st.code, 1) << log;
  EXPECT_NE(log.find(p + ":2: duration: expected a number"), std::string::npos) << log;
}

TEST(BadInput, OutOfRangeInNestedVehicleFile) {
  TempDir dir;
  const std::string v = dir.file("heavy.yaml",
                                 "name: brick\nmass: -1.0\ninertia: [0.03, 0.03, 0.05]\nrotors: []\n"
                                 "thrust_constant: 5.84e-6\nmoment_constant: 0.06\nmotor_tau_up: 0.0125\n"
                                 "motor_tau_down: 0.025\nmax_rotor_speed: 1100\n");
  const std::string p = dir.file("plant.yaml", "vehicles:\n  - model: " + v + "\n");
  std::string log;
  const ExitStatus st = run_cmd({bin("rotorguard-plant"), "--config", p, "--domain", "51"}, dir, &log);
  ASSERT_FALSE(st.timed_out);
  EXPECT_EQ(st.code, 1) << log;
  EXPECT_NE(log.find(v + ":2: mass:"), std::string::npos) << log;
}

TEST(BadInput, MissingFileIsNamed) {
  TempDir dir;
  std::string log;
  const std::string missing = dir.path("nope.yaml");
  for (const char* binary : {"rotorguard-plant", "rotorguard-controller", "rotorguard-launch"}) {
    std::vector<std::string> argv{bin(binary)};
    if (std::string(binary) == "rotorguard-launch") argv.push_back(missing);
    else argv.insert(argv.end(), {"--config", missing});
    const ExitStatus st = run_cmd(argv, dir, &log);
    ASSERT_FALSE(st.timed_out) << binary;
    EXPECT_NE(st.code, 0) << binary << ": " << log;
    EXPECT_NE(log.find(missing), std::string::npos) << binary << ": " << log;
    EXPECT_NE(log.find("cannot open"), std::string::npos) << binary << ": " << log;
  }
}

TEST(BadInput, UnreachableControllerGivesClearErrorNotHang) {
  TempDir dir;
  const std::string p = dir.file("plant.yaml", plant_cfg("peer_timeout: 1.0\n"));
  std::string log;
  const ExitStatus st = run_cmd({bin("rotorguard-plant"), "--config", p, "--domain", "52"}, dir, &log);
  ASSERT_FALSE(st.timed_out) << "the plant hung without a controller";
  EXPECT_EQ(st.code, 1) << log;
  EXPECT_NE(log.find("no controller found on DDS domain 52"), std::string::npos) << log;
}

TEST(BadInput, UnreachablePlantGivesClearErrorNotHang) {
  TempDir dir;
  const std::string c = dir.file("controller.yaml", "peer_timeout: 1.0\n");
  std::string log;
  const ExitStatus st = run_cmd({bin("rotorguard-controller"), "--config", c, "--domain", "53"}, dir, &log);
  ASSERT_FALSE(st.timed_out) << "the controller hung without a plant";
  EXPECT_EQ(st.code, 1) << log;
  EXPECT_NE(log.find("no plant found on DDS domain 53"), std::string::npos) << log;
}

TEST(BadInput, BadCommandLineIsRefused) {
  TempDir dir;
  std::string log;
  const ExitStatus st = run_cmd({bin("rotorguard-plant"), "--clock", "sometimes"}, dir, &log);
  ASSERT_FALSE(st.timed_out);
  EXPECT_NE(st.code, 0);
  EXPECT_NE(log.find("--clock"), std::string::npos) << log;
}

// Waiting for room in the ring only works against a reliable writer; with a
// best-effort reader it is refused by the node itself, before any DDS entity.
TEST(BadInput, WaitingWhenFullOnABestEffortReaderIsRefused) {
  TempDir dir;
  std::string log;
  const ExitStatus st = run_cmd({bin("rotorguard-inference"), "--best-effort", "--when-full", "wait", "--domain", "53"},
                                dir, &log);
  ASSERT_FALSE(st.timed_out);
  EXPECT_EQ(st.code, 1);
  EXPECT_NE(log.find("--when-full wait needs the reliable IMU reader"), std::string::npos) << log;
}

// A preset is any spec shipped in config/campaigns (or config/models for the
// trainer); a name that is none of them is refused with the list of those
// that are, and nothing is flown or written.
TEST(BadInput, AnUnknownPresetIsRefusedWithTheShippedOnes) {
  TempDir dir;
  std::string log;
  const std::string out = dir.path("never.sqlite");
  ExitStatus st = run_cmd({bin("rotorguard-campaign"), "--preset", "no-such-preset", "--out", out, "--domain", "53"},
                          dir, &log);
  ASSERT_FALSE(st.timed_out);
  EXPECT_EQ(st.code, 1);
  EXPECT_NE(log.find("no preset 'no-such-preset' in config/campaigns ("), std::string::npos) << log;
  EXPECT_NE(log.find("ardupilot-25"), std::string::npos) << log;  // every shipped spec is a preset
  EXPECT_FALSE(std::filesystem::exists(out));
  log.clear();
  st = run_cmd({bin("rotorguard-train"), "--data", dir.file("data.sqlite", ""), "--preset", "no-such-preset", "--out", dir.path("m.rgm")}, dir,
               &log);
  EXPECT_EQ(st.code, 1);
  EXPECT_NE(log.find("no preset 'no-such-preset' in config/models ("), std::string::npos) << log;
  EXPECT_NE(log.find("family-commands"), std::string::npos) << log;
}

// A detector trained at another IMU rate than the campaign's: refused before
// anything flies, naming the model, both rates and what to do. The shipped
// default (the Iris's 500 Hz IMU model) on ArduPilot's logged 25 Hz
// stream; the PX4 model (250 Hz) on the default campaign (500 Hz).
TEST(BadInput, ACampaignsDetectorOfAnotherIMURateIsRefusedBeforeAnyFlight) {
  TempDir dir;
  const std::string out = dir.path("never.sqlite");
  std::string log;
  ExitStatus st = run_cmd({bin("rotorguard-campaign"), "--preset", "ardupilot-25", "--flights", "2", "--fault-reaction",
                           "on", "--out", out, "--domain", "53"},
                          dir, &log);
  ASSERT_FALSE(st.timed_out);
  EXPECT_EQ(st.code, 1);
  EXPECT_NE(log.find("config/models/default.rgm: the detector's model was trained on a 500 Hz IMU and the "
                     "campaign's IMU streams at 25 Hz: name a model for this stream"),
            std::string::npos)
      << log;
  EXPECT_FALSE(std::filesystem::exists(out));
  log.clear();
  st = run_cmd({bin("rotorguard-campaign"), "--preset", "default", "--flights", "2", "--fault-reaction", "paired",
                "--detector-model", source("config/models/px4-250.rgm"), "--out", out, "--domain", "53"},
               dir, &log);
  EXPECT_EQ(st.code, 1);
  EXPECT_NE(log.find("px4-250.rgm: the detector's model was trained on a 250 Hz IMU and the campaign's IMU streams at "
                     "500 Hz"),
            std::string::npos)
      << log;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(BadInput, BadHoldOfAConditionIsRefusedBeforeAnyWork) {
  TempDir dir;
  const std::string model = source("config/models/default.rgm");
  for (const char* bad : {"hover=100", "loss_signal=fast", "failure", "abrupt=-5"}) {
    std::string log;
    const ExitStatus st = run_cmd({bin("rotorguard-eval"), "--model", model, "--data", model, "--report",
                                   dir.path("r"), "--hold-ms-for", bad},
                                  dir, &log);
    ASSERT_FALSE(st.timed_out);
    EXPECT_EQ(st.code, 1) << bad;
    EXPECT_NE(log.find(std::string("--hold-ms-for ") + bad + ": expected COND=MS"), std::string::npos) << log;
  }
}

}  // namespace
}  // namespace rotorguard::testing

namespace rotorguard::testing {
namespace {

// A fault on a rotor the vehicle does not have, a negative severity or an
// unknown condition is refused at start-up with file:line: key.
TEST(BadInput, BadFaultsAreRefusedWithFileLineAndKey) {
  struct Case {
    const char* fault;
    const char* expect;
  } cases[] = {
      {"{condition: abrupt, rotor: 5, severity: 0.4, onset: 1.0}", "vehicles[0].faults[0].rotor:"},
      {"{condition: abrupt, rotor: 2, severity: -0.1, onset: 1.0}", "vehicles[0].faults[0].severity:"},
      {"{condition: wobble, rotor: 2, severity: 0.4, onset: 1.0}", "vehicles[0].faults[0].condition:"},
  };
  for (const Case& c : cases) {
    TempDir dir;
    const std::string p = dir.file("plant.yaml", "duration: 1.0\nvehicles:\n  - model: " +
                                                     source("config/vehicles/iris.yaml") + "\n    faults:\n      - " +
                                                     c.fault + "\n");
    std::string log;
    const ExitStatus st = run_cmd({bin("rotorguard-plant"), "--config", p, "--domain", "54"}, dir, &log);
    ASSERT_FALSE(st.timed_out);
    EXPECT_EQ(st.code, 1) << log;
    EXPECT_NE(log.find(p + ":5: " + c.expect), std::string::npos) << c.fault << "\n" << log;
  }
}

TEST(BadInput, RecorderRefusesAnExistingFileAndLeavesItAlone) {
  TempDir dir;
  const std::string out = dir.file("taken.sqlite", "someone's data");
  std::string log;
  const ExitStatus st = run_cmd({bin("rotorguard-recorder"), "--out", out, "--domain", "51"}, dir, &log);
  ASSERT_FALSE(st.timed_out);
  EXPECT_EQ(st.code, 1) << log;
  EXPECT_NE(log.find(out + ": exists"), std::string::npos) << log;
  std::ifstream in(out);
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(in)), {}), "someone's data");
}

TEST(BadInput, RecorderNamesAnUnwritableOutput) {
  TempDir dir;
  const std::string out = dir.path("no/such/dir/run.sqlite");
  std::string log;
  const ExitStatus st = run_cmd({bin("rotorguard-recorder"), "--out", out, "--domain", "51"}, dir, &log);
  ASSERT_FALSE(st.timed_out);
  EXPECT_EQ(st.code, 1) << log;
  EXPECT_NE(log.find(out), std::string::npos) << log;
}

TEST(BadInput, BadWindInAPlantFileNamesTheGustKey) {
  TempDir dir;
  const std::string p = dir.file(
      "plant.yaml", "clock: lockstep\nduration: 1.0\nvehicles:\n  - model: " + source("config/vehicles/iris.yaml") +
                        "\n    wind: {speed: 3, gusts: [{onset: 1, duration: -2, amplitude: 3}]}\n");
  std::string log;
  const ExitStatus st = run_cmd({bin("rotorguard-plant"), "--config", p, "--domain", "51"}, dir, &log);
  ASSERT_FALSE(st.timed_out);
  EXPECT_EQ(st.code, 1) << log;
  EXPECT_NE(log.find(p + ":5: vehicles[0].wind.gusts[0].duration:"), std::string::npos) << log;
}

}  // namespace
}  // namespace rotorguard::testing
