// The model the repository ships (config/models/default.rgm), the one
// rotorguard-inference runs by default: it is what its preset says it is, and
// it works on flights it has never seen, flown now by the real services
// (rotorguard-campaign) with the current physics. A change to the plant, the
// fault models or the IMU that leaves the shipped model behind fails here;
// regenerate it with the command in config/models/default.yaml.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <fstream>

#include "dataset/dataset.hpp"
#include "labels/labels.hpp"
#include "model/model_file.hpp"
#include "model/network_json.hpp"
#include "fleet.hpp"
#include "process.hpp"
#include "train/train_config.hpp"

namespace rotorguard::testing {
namespace {

const std::string kModel = source("config/models/default.rgm");

TEST(ShippedModel, IsTheDefaultPresetsNetworksOnTheImuChannels) {
  const model::ModelFile m = model::load(kModel);
  const train::TrainConfig preset = train::load_train_config(source("config/models/default.yaml"));
  EXPECT_EQ(m.architecture, model::to_json(preset.network));
  EXPECT_EQ(m.input_kind, model::kImuWindow);
  EXPECT_EQ(m.window, preset.input.window);
  // The IMU's six channels first, then what the preset derives from them; no
  // motor commands, which not every vehicle publishes.
  EXPECT_FALSE(preset.input.motor_commands);
  EXPECT_EQ(m.channel_names, dataset::channel_names(preset.input));
  EXPECT_EQ(m.channels, static_cast<int>(m.channel_names.size()));
  ASSERT_GE(m.channel_names.size(), 6u);
  EXPECT_EQ(std::vector<std::string>(m.channel_names.begin(), m.channel_names.begin() + 6),
            (std::vector<std::string>{"gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"}));
  EXPECT_DOUBLE_EQ(m.imu_rate_hz, 500.0);
  EXPECT_EQ(m.class_names, labels::label_names());
  // Trained by the preset, as the command in its comment says, and as the
  // preset says: its input windows, optimiser and seeds, one network per seed.
  const nlohmann::json& t = m.training;
  EXPECT_EQ(t.at("preset"), "default");
  EXPECT_NE(t.at("command").get<std::string>().find("--preset default"), std::string::npos);
  EXPECT_EQ(t.at("input").at("stride"), preset.input.stride);
  EXPECT_EQ(t.at("input").at("hover_stride"), preset.input.hover_stride);
  EXPECT_EQ(t.at("input").at("onset_stride"), preset.input.onset_stride);
  EXPECT_EQ(t.at("input").at("onset_span"), preset.input.onset_span);
  EXPECT_EQ(t.at("batch"), preset.trainer.batch_size);
  EXPECT_FLOAT_EQ(t.at("optimizer").at("learning_rate").get<float>(), preset.trainer.optimizer.learning_rate);
  EXPECT_FLOAT_EQ(t.at("optimizer").at("lr_decay").get<float>(), preset.lr_decay);
  if (preset.patience == 0) {
    EXPECT_EQ(t.at("epochs_run"), preset.trainer.epochs);
  }
  ASSERT_EQ(preset.seeds.size(), m.members.size() + 1);
  EXPECT_EQ(t.at("seed"), preset.seeds[0]);
  for (std::size_t i = 0; i < m.members.size(); ++i) {
    EXPECT_EQ(m.members[i].architecture, m.architecture) << i;
    EXPECT_EQ(m.members[i].training.at("seed"), preset.seeds[i + 1]) << i;
    EXPECT_NE(m.members[i].parameters, m.parameters) << i;  // another network, not a copy
  }
  EXPECT_EQ(m.training.at("data_fingerprint").get<std::string>().rfind("crc32:", 0), 0u);
  EXPECT_NE(model::network_of(m, kModel), nullptr);
  // Small enough to ship in the repository.
  std::ifstream f(kModel, std::ios::binary | std::ios::ate);
  EXPECT_LT(static_cast<long>(f.tellg()), 512 * 1024);
}

// The models for autopilot streams are their presets' too: network, input,
// rate, seeds (one network per seed) and decision rule.
TEST(ShippedModel, TheAutopilotModelsAreTheirPresets) {
  const std::pair<const char*, double> models[] = {{"px4-250", 250.0}, {"px4-100", 100.0}, {"ardupilot", 166.66666666666666}};
  for (const auto& [name, rate] : models) {
    SCOPED_TRACE(name);
    const std::string path = source(std::string("config/models/") + name + ".rgm");
    const model::ModelFile m = model::load(path);
    const train::TrainConfig preset = train::load_train_config(source(std::string("config/models/") + name + ".yaml"));
    EXPECT_EQ(m.architecture, model::to_json(preset.network));
    EXPECT_EQ(m.window, preset.input.window);
    EXPECT_EQ(m.channel_names, dataset::channel_names(preset.input));
    EXPECT_NEAR(m.imu_rate_hz, rate, 0.01);
    EXPECT_EQ(m.min_fault_probability, preset.min_fault_probability);
    EXPECT_EQ(m.min_fault_probability_for, preset.min_fault_probability_for);
    ASSERT_EQ(preset.seeds.size(), m.members.size() + 1);
    EXPECT_EQ(m.training.at("seed"), preset.seeds[0]);
    for (std::size_t i = 0; i < m.members.size(); ++i) EXPECT_EQ(m.members[i].training.at("seed"), preset.seeds[i + 1]);
  }
}

// Eight fresh flights (seed 3, never in the default campaign): two nominal, two
// of each of abrupt, destabilize and failure on different rotors, in light
// wind, faults at 10-14 s of 24 s.
std::string spec_yaml() {
  return "name: shipped-check\nflights: 8\nduration: 24.0\n"
         "labels: {hover: 1, stabilize: 0, abrupt: 1, destabilize: 1, loss_signal: 0, failure: 1}\n"
         "fault: {onset: [10.0, 14.0], severity: {abrupt: [0.3, 0.5], destabilize: [0.5, 1.0]}}\n"
         "wind: {speed: [0.0, 5.0], turbulence_w20: [0.0, 5.0]}\nstart_altitude: 8.0\n"
         "mission: {kinds: {hover: 1, random: 1}, speed: [0.5, 2.0], waypoints: 3}\n"
         "vehicle: " + source("config/vehicles/iris.yaml") + "\ngains: " + source("config/gains/paper_table1.yaml") +
         "\n";
}

TEST(ShippedModel, DetectsFreshFaultsFlownByTheRealServices) {
  TempDir dir;
  const std::string rec = dir.path("fresh.sqlite");
  {
    Fleet fleet(dir, 61);
    Child& c = fleet.start("rotorguard-campaign", {"--preset", dir.file("spec.yaml", spec_yaml()), "--seed", "3",
                   "--out", rec, "--no-progress", "--work-dir", dir.path("work")}, "campaign");
    const ExitStatus st = c.wait(std::chrono::seconds(240));
    ASSERT_EQ(st.code, 0) << c.log();
  }
  Child e({bin("rotorguard-eval"), "--model", kModel, "--data", rec, "--report", dir.path("report"), "--flights",
           "all", "--timelines", "0"},
          dir.path("eval.log"));
  ASSERT_EQ(e.wait(std::chrono::seconds(240)).code, 0) << e.log();
  std::ifstream in(dir.path("report/metrics.json"));
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["flights"], 8);
  const auto& lat = j["latency_ms"];
  SCOPED_TRACE(lat.dump());
  // Every failure and destabilize caught, rotor and all, within 200 ms (on the
  // default campaign's test flights the model's medians are 13 and 17 ms).
  for (const char* c : {"failure", "destabilize"}) {
    EXPECT_EQ(lat[c]["n"], 2) << c;
    EXPECT_EQ(lat[c]["missed"], 0) << c;
    EXPECT_LE(lat[c]["median"].get<double>(), 200.0) << c;
  }
  EXPECT_EQ(j["detection_latency_ms"]["abrupt"]["missed"], 0);
  EXPECT_GE(j["accuracy_6"].get<double>(), 0.9);
  EXPECT_EQ(j["false_alarms_per_hour"]["alarms"], 0);
}

// config/models/family.rgm, the family preset with per-rotor heads: what its
// preset says it is, and on fresh double faults flown now by the real services
// on the family's vehicles (seed 3: an abrupt or failed rotor and, with it, an
// abrupt loss on another) it names both faulty rotors of most of them. As
// shipped it named them in 7 of the 8 (median 336 ms), had 0.937 of the
// rotor conditions right and caught 3 of the 4 failures (median 6 ms).
const std::string kFamilyModel = source("config/models/family.rgm");

std::string double_fault_spec() {
  return "name: shipped-family-check\nflights: 10\nduration: 24.0\n"
         "labels: {hover: 1, stabilize: 0, abrupt: 2, destabilize: 0, loss_signal: 0, failure: 2}\n"
         "fault:\n  onset: [10.0, 12.0]\n  severity: {abrupt: [0.4, 0.6]}\n"
         "  second: {probability: 1.0, together: 1.0, conditions: {stabilize: 0, abrupt: 1, destabilize: 0, "
         "loss_signal: 0, failure: 0}}\n"
         "wind: {speed: [0.0, 5.0], turbulence_w20: [0.0, 5.0]}\nstart_altitude: 8.0\n"
         "mission: {kinds: {hover: 1, random: 1}, speed: [0.5, 2.0], waypoints: 3}\n"
         "vehicle: " + source("config/vehicles/iris.yaml") + "\nvehicle_family: " +
         source("config/vehicles/quadx-family.yaml") + "\ngains: " + source("config/gains/paper_table1.yaml") + "\n";
}

TEST(ShippedModel, TheFamilyModelIsItsPresetWithPerRotorHeads) {
  const model::ModelFile m = model::load(kFamilyModel);
  const train::TrainConfig preset = train::load_train_config(source("config/models/family.yaml"));
  EXPECT_EQ(m.architecture, model::to_json(preset.network));
  EXPECT_EQ(m.rotor_heads, 4);
  EXPECT_EQ(preset.trainer.rotor_heads, 4);
  EXPECT_EQ(m.channel_names, dataset::channel_names(preset.input));
  EXPECT_EQ(m.class_names, labels::label_names());
  EXPECT_EQ(m.training.at("preset"), "family");
  ASSERT_EQ(preset.seeds.size(), m.members.size() + 1);
  EXPECT_EQ(m.training.at("seed"), preset.seeds[0]);
  EXPECT_NE(model::network_of(m, kFamilyModel), nullptr);
  std::ifstream f(kFamilyModel, std::ios::binary | std::ios::ate);
  EXPECT_LT(static_cast<long>(f.tellg()), 512 * 1024);
}

// config/models/family-commands.rgm: the family preset with the motor
// commands as input, trained on the same campaign.
const std::string kFamilyCommandsModel = source("config/models/family-commands.rgm");

TEST(ShippedModel, TheFamilyCommandsModelIsItsPresetOnTheImuAndTheMotorCommands) {
  const model::ModelFile m = model::load(kFamilyCommandsModel);
  const train::TrainConfig preset = train::load_train_config(source("config/models/family-commands.yaml"));
  EXPECT_EQ(m.architecture, model::to_json(preset.network));
  EXPECT_EQ(m.rotor_heads, 4);
  EXPECT_TRUE(preset.input.motor_commands);
  EXPECT_EQ(m.channel_names, dataset::channel_names(preset.input));
  ASSERT_EQ(m.channel_names.size(), 14u);
  EXPECT_EQ(m.channel_names.back(), "u4");
  EXPECT_EQ(m.class_names, labels::label_names());
  EXPECT_EQ(m.training.at("preset"), "family-commands");
  EXPECT_EQ(m.training.at("seed"), preset.seeds[0]);
  // The same network as the family model's, on four more channels.
  const train::TrainConfig family = train::load_train_config(source("config/models/family.yaml"));
  EXPECT_EQ(model::to_json(family.network), model::to_json(preset.network));
  EXPECT_NE(model::network_of(m, kFamilyCommandsModel), nullptr);
}

// config/models/family-commands-3.rgm: three networks of the family-commands
// preset (seeds 1, 2 and 3), the first being family-commands.rgm's, joined by
// rotorguard-train --combine (an ensemble: the mean of their logits), with
// its own decision rule.
TEST(ShippedModel, TheThreeNetworkFamilyCommandsModelIsThePresetWithSeedsOneTwoAndThree) {
  const std::string path = source("config/models/family-commands-3.rgm");
  const model::ModelFile m = model::load(path), one = model::load(kFamilyCommandsModel);
  const train::TrainConfig preset = train::load_train_config(source("config/models/family-commands.yaml"));
  EXPECT_EQ(m.architecture, model::to_json(preset.network));
  EXPECT_EQ(m.channel_names, one.channel_names);
  EXPECT_EQ(m.mean, one.mean);
  EXPECT_EQ(m.rotor_heads, 4);
  EXPECT_EQ(m.parameters, one.parameters) << "its first network is family-commands.rgm's";
  ASSERT_EQ(m.members.size(), 2u);
  EXPECT_EQ(m.training.at("seed"), 1);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(m.members[k].training.at("seed"), int(k) + 2);
    EXPECT_EQ(m.members[k].architecture, m.architecture);
    EXPECT_NE(m.members[k].parameters, m.parameters);
    EXPECT_EQ(m.members[k].training.at("data_fingerprint"), one.training.at("data_fingerprint"));
  }
  EXPECT_NE(m.members[0].parameters, m.members[1].parameters);
  EXPECT_EQ(m.training.at("data_fingerprint"), one.training.at("data_fingerprint"));
  EXPECT_EQ(model::networks_of(m, path).size(), 3u);
  // Its decision rule, chosen on the validation flights of its campaign and
  // a nominal set (README, "Three networks"): failure, abrupt and loss of
  // signal weighed, the others not; family-commands.rgm weighs none.
  const std::array<double, 5> weights{1.0, 1.65, 1.0, 0.61, 7.39};  // stabilize .. failure
  for (std::size_t c = 0; c < weights.size(); ++c) {
    EXPECT_DOUBLE_EQ(m.condition_weight[c], weights[c]) << "condition " << c + 1;
    EXPECT_DOUBLE_EQ(one.condition_weight[c], 1.0);
  }
  EXPECT_NE(m.training.at("ensemble_command").get<std::string>().find("--weight-for failure=7.39"), std::string::npos);
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  EXPECT_LT(static_cast<long>(f.tellg()), 512 * 1024);
}

// Both family models on the same fresh double faults (the commands model
// reads the recording's motor commands). As shipped: family.rgm named both
// rotors in 7 of the 8, family-commands.rgm in 8.
TEST(ShippedModel, TheFamilyModelNamesBothRotorsOfFreshDoubleFaults) {
  TempDir dir;
  const std::string rec = dir.path("double.sqlite");
  {
    Fleet fleet(dir, 62);
    Child& c = fleet.start("rotorguard-campaign", {"--preset", dir.file("spec.yaml", double_fault_spec()), "--seed",
                   "3", "--out", rec, "--no-progress", "--work-dir", dir.path("work")}, "campaign");
    ASSERT_EQ(c.wait(std::chrono::seconds(240)).code, 0) << c.log();
  }
  for (const std::string& model : {kFamilyModel, kFamilyCommandsModel}) {
    SCOPED_TRACE(model);
    const std::string report = dir.path(model == kFamilyModel ? "report" : "report-commands");
    Child e({bin("rotorguard-eval"), "--model", model, "--data", rec, "--report", report, "--flights", "all",
             "--timelines", "0"},
            dir.path("eval.log"));
    ASSERT_EQ(e.wait(std::chrono::seconds(240)).code, 0) << e.log();
    std::ifstream in(report + "/metrics.json");
    const nlohmann::json j = nlohmann::json::parse(in);
    SCOPED_TRACE(j["rotors"].dump());
    EXPECT_EQ(j["flights"], 10);
    const nlohmann::json& r = j["rotors"];
    ASSERT_TRUE(r["estimated"].get<bool>());
    EXPECT_EQ(r["double_faults"]["flights"], 8);
    EXPECT_GE(r["double_faults"]["named"]["detected"].get<int>(), model == kFamilyModel ? 6 : 7);
    EXPECT_GE(r["condition_accuracy"].get<double>(), 0.9);
    EXPECT_LE(j["detection_latency_ms"]["failure"]["missed"].get<int>(), 1);
    EXPECT_LT(r["effectiveness_error"]["by_condition"]["nominal"]["mae"].get<double>(), 0.05);
    std::printf("%s: both rotors named in %d of 8, rotor conditions right %.3f, failure median %.1f ms\n",
                model.c_str(), r["double_faults"]["named"]["detected"].get<int>(),
                r["condition_accuracy"].get<double>(), j["detection_latency_ms"]["failure"]["median"].get<double>());
  }
}

}  // namespace
}  // namespace rotorguard::testing
