#include "model/model_file.hpp"
#include "model/network_json.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace m = rotorguard::model;

namespace {

m::ModelFile sample() {
  m::ModelFile f;
  f.architecture = nlohmann::json::array({{{"kind", "conv1d"}, {"filters", 2}, {"kernel", 3}}, {{"kind", "dense"}}});
  f.channels = 2;
  f.channel_names = {"gyro_x", "gyro_y"};
  f.window = 16;
  f.imu_rate_hz = 500;
  f.class_names = {"hover", "rotor 1 failure"};
  f.mean = {0.5f, -1.0f};
  f.stddev = {2.0f, 3.0f};
  f.training = {{"command", "rotorguard-train --data x.sqlite"}, {"data_fingerprint", "crc32:1234"}};
  f.parameter_shapes = {{"conv0.w", {2, 2, 3}}, {"conv0.b", {2}}};
  for (int i = 0; i < 14; ++i) f.parameters.push_back(0.1f * static_cast<float>(i) - 0.7f);
  f.parameters[3] = -0.0f;
  return f;
}

std::string temp(const char* name) {
  return (std::filesystem::temp_directory_path() /
          (std::string("rotorguard_model_") + name + "_" + std::to_string(::getpid()) + ".rgm")).string();
}

std::string bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}
void write(const std::string& path, const std::string& b) { std::ofstream(path, std::ios::binary) << b; }

std::string error_of(const std::string& path) {
  try {
    m::load(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ModelFile, RoundTripsExactly) {
  const std::string p = temp("round");
  m::save(p, sample());
  const m::ModelFile back = m::load(p);
  const m::ModelFile want = sample();
  ASSERT_EQ(back.parameters.size(), want.parameters.size());
  EXPECT_EQ(std::memcmp(back.parameters.data(), want.parameters.data(), 4 * want.parameters.size()), 0);  // bit for bit, -0 too
  EXPECT_EQ(back.architecture, want.architecture);
  EXPECT_EQ(back.class_names, want.class_names);
  EXPECT_EQ(back.mean, want.mean);
  EXPECT_EQ(back.stddev, want.stddev);
  EXPECT_EQ(back.window, 16);
  EXPECT_EQ(back.training["data_fingerprint"], "crc32:1234");
  EXPECT_EQ(back.parameter_shapes, want.parameter_shapes);
  EXPECT_FALSE(std::filesystem::exists(p + ".tmp"));
  std::filesystem::remove(p);
}

// The decision rule travels with the model; a file without one is argmax,
// and one outside [0, 1) is refused.
TEST(ModelFile, KeepsItsDecisionRule) {
  const std::string p = temp("decision");
  m::ModelFile with = sample();
  EXPECT_EQ(with.min_fault_probability, 0.0);
  m::save(p, with);
  EXPECT_EQ(m::load(p).min_fault_probability, 0.0);
  with.min_fault_probability = 0.5;
  m::save(p, with);
  EXPECT_EQ(m::load(p).min_fault_probability, 0.5);
  with.min_fault_probability = 1.5;
  m::save(p, with);
  try {
    (void)m::load(p);
    FAIL() << "a rule of 1.5 was loaded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("decision.min_fault_probability"), std::string::npos) << e.what();
  }
  // A condition's own threshold, alone or over the common one.
  with.min_fault_probability = 0.0;
  with.min_fault_probability_for[3] = 0.7;
  m::save(p, with);
  m::ModelFile back = m::load(p);
  EXPECT_EQ(back.min_fault_probability, 0.0);
  EXPECT_EQ(back.min_fault_probability_for, (rotorguard::labels::ConditionThresholds{-1, -1, -1, 0.7, -1}));
  with.min_fault_probability = 0.5;
  with.min_fault_probability_for[0] = 0.6;
  m::save(p, with);
  back = m::load(p);
  EXPECT_EQ(back.min_fault_probability, 0.5);
  EXPECT_EQ(back.min_fault_probability_for, (rotorguard::labels::ConditionThresholds{0.6, -1, -1, 0.7, -1}));
  with.min_fault_probability_for[4] = 1.0;
  m::save(p, with);
  try {
    (void)m::load(p);
    FAIL() << "a failure threshold of 1 was loaded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("decision.for.failure"), std::string::npos) << e.what();
  }
  // The conditions' weights: absent is 1.
  with.min_fault_probability_for = rotorguard::labels::kNoConditionThresholds;
  with.min_fault_probability = 0.0;
  m::save(p, with);
  EXPECT_EQ(m::load(p).condition_weight, rotorguard::labels::kNoConditionWeights);
  with.condition_weight[4] = 20.0;
  with.condition_weight[1] = 0.5;
  m::save(p, with);
  back = m::load(p);
  EXPECT_EQ(back.condition_weight, (rotorguard::labels::ConditionWeights{1, 0.5, 1, 1, 20}));
  EXPECT_EQ(back.min_fault_probability, 0.0);
  with.condition_weight[4] = 0.0;
  m::save(p, with);
  try {
    (void)m::load(p);
    FAIL() << "a failure weight of 0 was loaded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("decision.weight_for.failure"), std::string::npos) << e.what();
  }
  std::filesystem::remove(p);
}

TEST(ModelFile, EveryBadFileIsRefusedWithItsReason) {
  const std::string p = temp("bad");
  m::save(p, sample());
  const std::string good = bytes(p);

  EXPECT_EQ(error_of(p + ".missing"), p + ".missing: no such model file");

  write(p, good.substr(0, good.size() - 9));
  EXPECT_NE(error_of(p).find(p + ": truncated"), std::string::npos) << error_of(p);
  write(p, good.substr(0, 15));
  EXPECT_NE(error_of(p).find(p + ": truncated"), std::string::npos) << error_of(p);

  std::string flipped = good;
  flipped[flipped.size() / 2] ^= 0x10;
  write(p, flipped);
  EXPECT_EQ(error_of(p), p + ": corrupted (CRC-32 mismatch)");

  std::string version = good;
  version[8] = 3;
  write(p, version);
  EXPECT_EQ(error_of(p), p + ": model format version 3; this build reads versions 1 and 2");

  write(p, "#!/bin/sh\necho not a model\n");
  EXPECT_EQ(error_of(p), p + ": not a rotorguard model (bad magic)");

  write(p, good + "x");
  EXPECT_NE(error_of(p).find("trailing bytes"), std::string::npos);

  // Shapes that do not add up to the parameters (a well-formed, checksummed file).
  m::ModelFile mismatched = sample();
  mismatched.parameter_shapes[0].second = {2, 2, 4};
  m::save(p, mismatched);
  EXPECT_EQ(error_of(p), p + ": the header's parameter shapes hold 18 values, the file 14");

  m::ModelFile channels = sample();
  channels.mean.push_back(0.0f);
  m::save(p, channels);
  EXPECT_NE(error_of(p).find("do not match its 2 input channels"), std::string::npos) << error_of(p);
  std::filesystem::remove(p);
}

TEST(ModelFile, AnEnsembleRoundTripsWithEveryMember) {
  const std::string p = temp("ensemble");
  m::ModelFile want = sample();
  m::ModelMember second;
  second.architecture = want.architecture;
  second.parameter_shapes = {{"conv0.w", {2, 2, 3}}, {"conv0.b", {2}}, {"dense.w", {1, 1}}};
  for (int i = 0; i < 15; ++i) second.parameters.push_back(1.5f - 0.25f * static_cast<float>(i));
  second.training = {{"seed", 2}};
  want.members.push_back(second);
  m::save(p, want);
  EXPECT_EQ(bytes(p)[8], 2);  // format version 2: an ensemble
  const m::ModelFile back = m::load(p);
  EXPECT_EQ(back.parameters, want.parameters);
  ASSERT_EQ(back.members.size(), 1u);
  EXPECT_EQ(back.members[0].parameters, second.parameters);
  EXPECT_EQ(back.members[0].parameter_shapes, second.parameter_shapes);
  EXPECT_EQ(back.members[0].training, second.training);

  // One network stays format version 1, which this build reads as before.
  m::save(p, sample());
  EXPECT_EQ(bytes(p)[8], 1);
  EXPECT_TRUE(m::load(p).members.empty());

  // A member whose shapes do not add up to the file's values.
  want.members[0].parameter_shapes.back().second = {1, 2};
  m::save(p, want);
  EXPECT_EQ(error_of(p), p + ": the header's parameter shapes hold 30 values, the file 29");
  std::filesystem::remove(p);
}

// A well-formed, checksummed file whose architecture is not the network its
// weights belong to: refused when the network is built, naming which network.
TEST(ModelFile, AnArchitectureThatDoesNotFitItsWeightsIsRefused) {
  const std::string p = temp("arch");
  m::ModelFile f = sample();
  // conv1d 2 x 2 x 3 + 2, then global_avg_pool and a dense 2 x 2 + 2: 20 values; the file has 14.
  f.architecture = nlohmann::json::array({{{"kind", "conv1d"}, {"filters", 2}, {"kernel", 3}},
                                          {{"kind", "global_avg_pool"}},
                                          {{"kind", "dense"}}});
  m::save(p, f);
  const m::ModelFile loaded = m::load(p);
  try {
    m::network_of(loaded, p);
    ADD_FAILURE() << "built a network from weights that do not fit it";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), (p + ": model does not fit its architecture: the architecture has 20 parameters, the file 14")
                               .c_str());
  }
  // The same for a member of an ensemble, named by its place.
  m::ModelFile ens = sample();
  // The first network fits (conv1d 2 x 2 x 3 + 2, then the mean: 2 logits), the
  // second has three filters on the same 14 values.
  ens.architecture = nlohmann::json::array({{{"kind", "conv1d"}, {"filters", 2}, {"kernel", 3}},
                                            {{"kind", "global_avg_pool"}}});
  ens.parameter_shapes = {{"0.conv1d.weight", {2, 2, 3}}, {"0.conv1d.bias", {2}}};
  m::ModelMember second;
  second.architecture = nlohmann::json::array({{{"kind", "conv1d"}, {"filters", 3}, {"kernel", 3}},
                                               {{"kind", "global_avg_pool"}}});
  second.parameter_shapes = ens.parameter_shapes;
  second.parameters = ens.parameters;
  ens.members.push_back(second);
  m::save(p, ens);
  try {
    m::networks_of(m::load(p), p);
    ADD_FAILURE() << "built an ensemble whose second member does not fit its weights";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(p + ": ensemble member 2 does not fit its architecture"), std::string::npos)
        << e.what();
  }
  std::filesystem::remove(p);
}

// Per-rotor heads: the header says them ("heads": {"rotors": 4}), a network
// built from the file has the classes' outputs and the heads' 28; a file
// without them has none; any other count is refused.
TEST(ModelFile, PerRotorHeadsRoundTripAndSizeTheNetwork) {
  const std::string p = temp("heads");
  m::ModelFile f = sample();
  f.architecture = nlohmann::json::array({{{"kind", "global_avg_pool"}}, {{"kind", "dense"}}});
  f.rotor_heads = 4;
  const int outputs = 2 + 28;
  f.parameter_shapes = {{"1.dense.weight", {outputs, 2}}, {"1.dense.bias", {outputs}}};
  f.parameters.assign(std::size_t(outputs) * 3, 0.25f);
  m::save(p, f);
  const m::ModelFile back = m::load(p);
  EXPECT_EQ(back.rotor_heads, 4);
  EXPECT_EQ(back.outputs(), outputs);
  EXPECT_EQ(m::network_of(back, p)->classes(), outputs);
  EXPECT_EQ(m::load(p).outputs(), outputs);
  m::save(p, sample());
  EXPECT_EQ(m::load(p).rotor_heads, 0);
  f.rotor_heads = 3;
  m::save(p, f);
  EXPECT_NE(error_of(p).find("heads.rotors is 3, not 0 or 4"), std::string::npos) << error_of(p);
  std::filesystem::remove(p);
}
