// The inference engine without DDS: the streaming CNN per vehicle against the
// full-window network, the checks that drop samples, the vehicle table and
// the debounced state.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "dataset/dataset.hpp"
#include "labels/labels.hpp"
#include "inference/engine.hpp"
#include "model/network_json.hpp"

namespace rotorguard::inference {
namespace {

// The default table's failure hold (labels::kDefaultHoldMs) [ns].
constexpr std::uint64_t kFailureHoldNs = std::uint64_t(labels::kDefaultHoldMs[4]) * 1'000'000;

constexpr int kWindow = 64;

// A small streamable network on gyro, specific force and the vibration
// products, 21 labels, random weights (seed), and its normalisation.
model::ModelFile small_model(std::uint64_t seed = 3, bool streamable = true, bool products = true,
                             double imu_rate_hz = 500, int rotor_heads = 0, bool motor_commands = false) {
  const cnn::NetworkSpec spec =
      streamable ? cnn::NetworkSpec{cnn::LayerSpec::conv1d(8, 3, 1), cnn::LayerSpec::relu(),
                                    cnn::LayerSpec::conv1d(8, 3, 2), cnn::LayerSpec::relu(),
                                    cnn::LayerSpec::avg_pool1d(4),   cnn::LayerSpec::conv1d(8, 3, 2),
                                    cnn::LayerSpec::relu(),          cnn::LayerSpec::last_step(),
                                    cnn::LayerSpec::dense()}
                 : cnn::NetworkSpec{cnn::LayerSpec::conv1d(8, 3, 1), cnn::LayerSpec::global_avg_pool(),
                                    cnn::LayerSpec::dense()};
  dataset::WindowSpec w;
  w.window = kWindow;
  w.vibration_products = products;
  w.motor_commands = motor_commands;
  model::ModelFile m;
  m.architecture = model::to_json(spec);
  m.channel_names = dataset::channel_names(w);
  m.channels = static_cast<int>(m.channel_names.size());
  m.window = kWindow;
  m.imu_rate_hz = imu_rate_hz;
  m.class_names = labels::label_names();
  for (int c = 0; c < m.channels; ++c) {
    m.mean.push_back(c == 5 ? -9.8f : 0.01f * c);
    m.stddev.push_back(c < 6 ? 0.5f : 0.05f);
  }
  m.rotor_heads = rotor_heads;
  cnn::Network net(spec, m.channels, kWindow, m.outputs(), seed);
  m.parameters = net.flat_parameters();
  for (const auto& p : net.parameters()) m.parameter_shapes.emplace_back(p.name, p.shape);
  return m;
}

// Sample k of vehicle v: a hover-like signal with noise, stamp (k + 1) x 2 ms.
ImuIn sample(std::uint32_t v, std::uint64_t k, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 0.3);
  ImuIn s;
  s.vehicle_id = v;
  s.seq = k;
  s.stamp_ns = (k + 1) * 2'000'000;
  for (int i = 0; i < 3; ++i) s.gyro[i] = n(rng) + 0.1 * std::sin(0.05 * double(k) + v + i);
  s.force[0] = n(rng), s.force[1] = n(rng), s.force[2] = -9.81 + n(rng);
  return s;
}

TEST(Engine, DetectionsEqualTheFullWindowNetworkOnTheNormalisedChannels) {
  const model::ModelFile m = small_model();
  Engine engine(m, "small.rgm", EngineOptions{});
  auto net = model::network_of(m, "small.rgm");
  std::mt19937_64 rng(1);
  // Two vehicles interleaved: each keeps its own window.
  std::vector<std::vector<float>> columns(3);  // per vehicle: [t][c], normalised
  std::vector<float> prev(6), full(21), window(std::size_t(m.channels) * kWindow);
  std::vector<std::vector<float>> last_raw(3, std::vector<float>(6));
  int compared = 0;
  double worst = 0;
  for (std::uint64_t k = 0; k < 300; ++k) {
    for (std::uint32_t v = 1; v <= 2; ++v) {
      const ImuIn s = sample(v, k, rng);
      // The channels as the recording's windows make them (dataset.cpp).
      float x[10];
      for (int i = 0; i < 3; ++i) x[i] = float(s.gyro[i]), x[3 + i] = float(s.force[i]);
      dataset::vibration_products(x, k == 0 ? x : last_raw[v].data(), x + 6);
      std::copy(x, x + 6, last_raw[v].begin());
      for (int c = 0; c < 10; ++c) columns[v].push_back((x[c] - m.mean[std::size_t(c)]) / m.stddev[std::size_t(c)]);
      DetectionRecord d;
      ASSERT_TRUE(engine.process(s, 0, d));
      EXPECT_EQ(d.vehicle_id, v);
      EXPECT_EQ(d.stamp_ns, s.stamp_ns);
      if (int(k) + 1 < engine.receptive_field()) {
        EXPECT_EQ(d.state, DetectionState::kWarmingUp);
        continue;
      }
      EXPECT_NE(d.state, DetectionState::kWarmingUp);
      if (int(k) + 1 < kWindow) continue;
      for (int c = 0; c < 10; ++c)
        for (int t = 0; t < kWindow; ++t)
          window[std::size_t(c) * kWindow + t] = columns[v][(k + 1 - kWindow + t) * 10 + c];
      net->predict(window.data(), full.data());
      int top = 0;
      for (int j = 0; j < 21; ++j) {
        worst = std::max(worst, double(std::abs(full[std::size_t(j)] - d.probabilities[std::size_t(j)])));
        if (full[std::size_t(j)] > full[std::size_t(top)]) top = j;
      }
      EXPECT_EQ(int(d.condition), labels::condition_of(top));
      EXPECT_EQ(int(d.rotor), labels::rotor_of(top));
      EXPECT_EQ(d.classes, 21);
      // No per-rotor heads: the label's rotor in its condition, the others
      // hover; an effectiveness only where the condition fixes it.
      for (int r = 1; r <= 4; ++r) {
        const bool named = labels::rotor_of(top) == r;
        const int c = named ? labels::condition_of(top) : 0;
        EXPECT_EQ(int(d.rotor_conditions[std::size_t(r - 1)]), c);
        const float e = d.rotor_effectiveness[std::size_t(r - 1)];
        if (c == 0) EXPECT_EQ(e, 1.0f);
        else if (c == 5) EXPECT_EQ(e, 0.0f);
        else EXPECT_TRUE(std::isnan(e));
      }
      ++compared;
    }
  }
  EXPECT_EQ(compared, 2 * (300 - kWindow + 1));
  EXPECT_LT(worst, 1e-5);
  EXPECT_EQ(engine.vehicles(), 2);
  EXPECT_EQ(engine.counters().samples, 600u);
}

// A model with per-rotor heads: each detection's rotor conditions are the
// argmax of each rotor's six, its effectiveness the sigmoid of its logit,
// as the full-window network gives them; NaN while warming up.
TEST(Engine, PerRotorHeadsGiveEachRotorsConditionAndEffectiveness) {
  const model::ModelFile m = small_model(11, true, true, 500, 4);
  Engine engine(m, "heads.rgm", EngineOptions{});
  auto net = model::network_of(m, "heads.rgm");
  const cnn::Heads heads{21, 4};
  std::mt19937_64 rng(2);
  std::vector<float> columns, last(6), window(std::size_t(m.channels) * kWindow), logits(49), out(49);
  int compared = 0;
  double worst = 0;
  std::set<int> conditions_seen;
  for (std::uint64_t k = 0; k < 200; ++k) {
    ImuIn s = sample(1, k, rng);
    for (int i = 0; i < 3; ++i) s.gyro[i] += 2.0 * std::sin(0.2 * double(k) * (i + 1));  // move the outputs about
    float x[10];
    for (int i = 0; i < 3; ++i) x[i] = float(s.gyro[i]), x[3 + i] = float(s.force[i]);
    dataset::vibration_products(x, k == 0 ? x : last.data(), x + 6);
    std::copy(x, x + 6, last.begin());
    for (int c = 0; c < 10; ++c) columns.push_back((x[c] - m.mean[std::size_t(c)]) / m.stddev[std::size_t(c)]);
    DetectionRecord d;
    ASSERT_TRUE(engine.process(s, 0, d));
    if (d.state == DetectionState::kWarmingUp) {
      for (float e : d.rotor_effectiveness) EXPECT_TRUE(std::isnan(e));
      continue;
    }
    if (int(k) + 1 < kWindow) continue;
    for (int c = 0; c < 10; ++c)
      for (int t = 0; t < kWindow; ++t) window[std::size_t(c) * kWindow + t] = columns[(k + 1 - kWindow + t) * 10 + c];
    net->predict_logits(window.data(), logits.data());
    cnn::activate(logits.data(), heads, out.data());
    for (int r = 0; r < 4; ++r) {
      const float* pc = out.data() + heads.rotor_condition(r);
      const int c = int(std::max_element(pc, pc + 6) - pc);
      EXPECT_EQ(int(d.rotor_conditions[std::size_t(r)]), c);
      conditions_seen.insert(c);
      worst = std::max(worst, double(std::abs(d.rotor_effectiveness[std::size_t(r)] - out[std::size_t(heads.effectiveness(r))])));
    }
    for (int j = 0; j < 21; ++j) worst = std::max(worst, double(std::abs(d.probabilities[std::size_t(j)] - out[std::size_t(j)])));
    ++compared;
  }
  EXPECT_EQ(compared, 200 - kWindow + 1);
  EXPECT_LT(worst, 1e-5);
  EXPECT_GE(conditions_seen.size(), 2u);  // the comparison saw more than one answer
}

// A 6-condition model names no rotor: a fault detection's rotors are all
// unknown (NaN effectiveness, hover conditions), a hover one's all nominal.
TEST(Engine, ASixConditionModelsFaultKnowsNoRotorsState) {
  model::ModelFile m = small_model(4);
  m.class_names = labels::condition_names();
  const cnn::NetworkSpec spec = model::spec_from_json(m.architecture);
  cnn::Network net(spec, m.channels, kWindow, 6, 4);
  m.parameters = net.flat_parameters();
  m.parameter_shapes.clear();
  for (const auto& p : net.parameters()) m.parameter_shapes.emplace_back(p.name, p.shape);
  Engine engine(m, "six.rgm", EngineOptions{});
  std::mt19937_64 rng(3);
  int faults = 0, hovers = 0;
  for (std::uint64_t k = 0; k < 300; ++k) {
    ImuIn s = sample(1, k, rng);
    s.gyro[0] += 3.0 * std::sin(0.3 * double(k));
    DetectionRecord d;
    ASSERT_TRUE(engine.process(s, 0, d));
    if (d.state == DetectionState::kWarmingUp) continue;
    EXPECT_EQ(d.rotor, 0);
    for (std::size_t r = 0; r < 4; ++r) {
      EXPECT_EQ(d.rotor_conditions[r], FaultCondition::kHover);
      if (d.condition == FaultCondition::kHover) EXPECT_EQ(d.rotor_effectiveness[r], 1.0f);
      else EXPECT_TRUE(std::isnan(d.rotor_effectiveness[r]));
    }
    (d.condition == FaultCondition::kHover ? hovers : faults)++;
  }
  EXPECT_GT(faults, 0);
  EXPECT_GT(hovers + faults, 200);
}

// The decision rule: a fault label below the model's min_fault_probability
// is hover, in the published condition and in what the debouncer sees; the
// probabilities and the margin stay the network's. An option overrides the
// model's rule (0: argmax).
TEST(Engine, AFaultLabelBelowTheModelsMinimumProbabilityIsHover) {
  model::ModelFile m = small_model(5);
  m.min_fault_probability = 0.2;
  for (const double option : {-1.0, 0.0, 0.6}) {
    EngineOptions o;
    o.min_fault_probability = option;
    Engine engine(m, "small.rgm", o);
    const double rule = option < 0.0 ? 0.2 : option;
    EXPECT_EQ(engine.min_fault_probability(), rule);
    std::mt19937_64 rng(2);
    int fault_tops = 0, made_hover = 0, compared = 0;
    for (std::uint64_t k = 0; k < 400; ++k) {
      DetectionRecord d;
      ASSERT_TRUE(engine.process(sample(1, k, rng), 0, d));
      if (d.state == DetectionState::kWarmingUp) continue;
      const float* p = d.probabilities.data();
      const int argmax = labels::decide_label(p, 21, 0.0);
      const int decided = labels::decide_label(p, 21, rule);
      EXPECT_EQ(int(d.condition), labels::condition_of(decided));
      EXPECT_EQ(int(d.rotor), labels::rotor_of(decided));
      float second = -1.0f;
      for (int j = 0; j < 21; ++j)
        if (j != argmax) second = std::max(second, p[j]);
      EXPECT_NEAR(d.margin, p[argmax] - second, 1e-6);
      fault_tops += argmax != 0;
      made_hover += argmax != 0 && decided == 0;
      ++compared;
    }
    EXPECT_GT(compared, 300);
    EXPECT_GT(fault_tops, 0) << "the random network never tops a fault label: the test shows nothing";
    if (rule == 0.0) {
      EXPECT_EQ(made_hover, 0);
    }
    if (rule == 0.6) {
      EXPECT_EQ(made_hover, fault_tops) << "a random network is never that sure";
    }
  }
}

// A condition's own threshold from the model file, or from the option (which
// alone, with the common option, replaces the model's).
TEST(Engine, AConditionsOwnThresholdDecidesItsLabels) {
  model::ModelFile m = small_model(5);
  m.min_fault_probability = 0.0;
  m.min_fault_probability_for[3] = 0.95;  // loss signal: a random network is never that sure
  for (int variant = 0; variant < 3; ++variant) {
    EngineOptions o;
    if (variant == 1) o.min_fault_probability = 0.0;  // the common option drops the model's own
    if (variant == 2) o.min_fault_probability_for[4] = 0.95;  // failure too, the model's loss signal kept
    Engine engine(m, "small.rgm", o);
    labels::ConditionThresholds expected = variant == 1 ? labels::kNoConditionThresholds : m.min_fault_probability_for;
    if (variant == 2) expected[4] = 0.95;
    EXPECT_EQ(engine.min_fault_probability_for(), expected);
    std::mt19937_64 rng(2);
    int loss_tops = 0, other_fault_calls = 0;
    for (std::uint64_t k = 0; k < 400; ++k) {
      DetectionRecord d;
      ASSERT_TRUE(engine.process(sample(1, k, rng), 0, d));
      if (d.state == DetectionState::kWarmingUp) continue;
      const float* p = d.probabilities.data();
      const int argmax = labels::decide_label(p, 21, 0.0);
      EXPECT_EQ(int(d.condition), labels::condition_of(labels::decide_label(p, 21, 0.0, expected)));
      loss_tops += labels::condition_of(argmax) == 4;
      if (variant != 1 && labels::condition_of(argmax) == 4) {
        EXPECT_EQ(int(d.condition), 0);
      }
      other_fault_calls += argmax != 0 && labels::condition_of(argmax) != 4 && int(d.condition) != 0;
    }
    EXPECT_GT(loss_tops, 0) << "the random network never tops a loss-signal label: the test shows nothing";
    if (variant != 2) {
      EXPECT_GT(other_fault_calls, 0) << "the other conditions keep the common rule";
    }
  }
}

// The conditions' weights from the model file, or one from the option over
// the model's: the published condition is the weighted decision's, the
// probabilities and the margin stay the network's.
TEST(Engine, AConditionsWeightFromTheModelOrTheOptionDecidesItsLabels) {
  model::ModelFile m = small_model(5);
  m.condition_weight[4] = 1000.0;  // failure: a random network's failure labels then top every window
  for (int variant = 0; variant < 2; ++variant) {
    EngineOptions o;
    if (variant == 1) o.condition_weight[4] = 1.0;  // the option gives failure its plain prior back
    Engine engine(m, "small.rgm", o);
    labels::ConditionWeights expected = m.condition_weight;
    if (variant == 1) expected[4] = 1.0;
    EXPECT_EQ(engine.condition_weight(), expected);
    std::mt19937_64 rng(2);
    int failures = 0, argmax_failures = 0, compared = 0;
    for (std::uint64_t k = 0; k < 400; ++k) {
      DetectionRecord d;
      ASSERT_TRUE(engine.process(sample(1, k, rng), 0, d));
      if (d.state == DetectionState::kWarmingUp) continue;
      const float* p = d.probabilities.data();
      const int decided = labels::decide_label(p, 21, 0.0, labels::kNoConditionThresholds, expected);
      EXPECT_EQ(int(d.condition), labels::condition_of(decided));
      EXPECT_EQ(int(d.rotor), labels::rotor_of(decided));
      const int argmax = labels::decide_label(p, 21, 0.0);
      float second = -1.0f;
      for (int j = 0; j < 21; ++j)
        if (j != argmax) second = std::max(second, p[j]);
      EXPECT_NEAR(d.margin, p[argmax] - second, 1e-6);  // the network's, not the weighted one's
      failures += int(d.condition) == 5;
      argmax_failures += labels::condition_of(labels::decide_label(p, 21, 0.0)) == 5;
      ++compared;
    }
    EXPECT_GT(compared, 300);
    if (variant == 0) {
      EXPECT_EQ(failures, compared) << "a weight of 1000 on failure";
    } else {
      EXPECT_EQ(failures, argmax_failures);
      EXPECT_LT(failures, compared);
    }
  }
}

TEST(Engine, BadSamplesAreCountedAndNeverReachTheWindow) {
  const model::ModelFile m = small_model();
  EngineOptions o;
  o.max_vehicles = 2;
  Engine engine(m, "small.rgm", o);
  Engine clean(m, "small.rgm", o);  // the same good samples only
  std::mt19937_64 rng(2), rng2(2);
  DetectionRecord d, e;
  std::uint64_t k = 0;
  const auto good = [&] {
    const ImuIn s = sample(7, k, rng);
    sample(7, k, rng2);
    ++k;
    return s;
  };
  for (int i = 0; i < 100; ++i) {
    const ImuIn s = good();
    ASSERT_TRUE(engine.process(s, 0, d));
    ASSERT_TRUE(clean.process(s, 0, e));
  }
  ImuIn bad = good();
  const ImuIn next = bad;
  bad.gyro[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(engine.process(bad, 0, d));
  bad = next;
  bad.force[2] = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(engine.process(bad, 0, d));
  bad = next;
  bad.gyro[0] = 1e3;  // beyond 2000 deg/s
  EXPECT_FALSE(engine.process(bad, 0, d));
  // The good sample with that stamp, then it again (duplicate) and an older one.
  ASSERT_TRUE(engine.process(next, 0, d));
  ASSERT_TRUE(clean.process(next, 0, e));
  EXPECT_FALSE(engine.process(next, 0, d));
  ImuIn old = next;
  old.stamp_ns -= 4'000'000;
  EXPECT_FALSE(engine.process(old, 0, d));
  // Two more vehicles: the third finds no slot.
  EXPECT_TRUE(engine.process(sample(8, 0, rng), 0, d));
  EXPECT_FALSE(engine.process(sample(9, 0, rng), 0, d));
  for (int i = 0; i < 20; ++i) {
    const ImuIn s = good();
    ASSERT_TRUE(engine.process(s, 0, d));
    ASSERT_TRUE(clean.process(s, 0, e));
    EXPECT_EQ(d.probabilities, e.probabilities) << "sample " << s.seq;  // nothing bad got in
  }
  const EngineCounters& c = engine.counters();
  EXPECT_EQ(c.non_finite, 2u);
  EXPECT_EQ(c.implausible, 1u);
  EXPECT_EQ(c.duplicate, 1u);
  EXPECT_EQ(c.out_of_order, 1u);
  EXPECT_EQ(c.no_slot, 1u);
  EXPECT_EQ(c.resets, 0u);
}

TEST(Engine, AGapRestartsTheWindowAndSilentVehiclesAreForgotten) {
  const model::ModelFile m = small_model();
  EngineOptions o;
  o.max_vehicles = 4;
  Engine engine(m, "small.rgm", o);
  std::mt19937_64 rng(3);
  DetectionRecord d;
  for (std::uint64_t k = 0; k < 80; ++k) ASSERT_TRUE(engine.process(sample(1, k, rng), 1000, d));
  EXPECT_EQ(d.state, DetectionState::kNominal);
  // 30 ms without samples (14 missing, beyond 2.5 periods; nothing filled in
  // by default): warming up again.
  ASSERT_TRUE(engine.process(sample(1, 95, rng), 2000, d));
  EXPECT_EQ(d.state, DetectionState::kWarmingUp);
  EXPECT_EQ(engine.counters().resets, 1u);
  EXPECT_EQ(engine.counters().filled, 0u);
  std::uint64_t k = 96;
  for (int i = 1; i < engine.receptive_field(); ++i) ASSERT_TRUE(engine.process(sample(1, k++, rng), 2000, d));
  EXPECT_EQ(d.state, DetectionState::kNominal);

  ASSERT_TRUE(engine.process(sample(2, 0, rng), 5000, d));
  EXPECT_EQ(engine.vehicles(), 2);
  EXPECT_EQ(engine.forget_silent(6000, 2000), 1);  // vehicle 1, last seen at 2000
  EXPECT_EQ(engine.vehicles(), 1);
  EXPECT_EQ(engine.counters().forgotten, 1u);
  // Vehicle 1 comes back as a new vehicle; vehicle 2 kept its window.
  ASSERT_TRUE(engine.process(sample(1, k++, rng), 7000, d));
  EXPECT_EQ(d.state, DetectionState::kWarmingUp);
  for (std::uint32_t v = 10; v < 30; ++v) {  // churn the table: insert and forget many
    engine.process(sample(v, 0, rng), 8000 + v, d);
    engine.forget_silent(8000 + v, 0);
  }
  EXPECT_EQ(engine.vehicles(), 1);  // the last one only
  ASSERT_TRUE(engine.process(sample(29, 1, rng), 9000, d));
  EXPECT_NE(engine.counters().no_slot, 1u);
}

// A stream that went back in time: after one forged sample stamped far in
// the future, and after a plant restarted from stamp 0, the vehicle's window
// restarts once restart_after samples in a row came behind its last stamp, in
// order; a stale sample, or the same old one again and again, never does.
TEST(Engine, AStreamGoneBackInTimeRestartsItsWindowAndStaleSamplesDoNot) {
  const model::ModelFile m = small_model();
  EngineOptions o;
  o.max_vehicles = 4;
  Engine engine(m, "small.rgm", o);
  std::mt19937_64 rng(5);
  DetectionRecord d;
  const int rf = engine.receptive_field();
  std::uint64_t k = 0;
  for (; k < 80; ++k) ASSERT_TRUE(engine.process(sample(1, k, rng), 1000, d));
  ASSERT_EQ(d.state, DetectionState::kNominal);

  // Stale samples: one old one, then the same old one 20 times. Dropped, no restart.
  ImuIn old = sample(1, 10, rng);
  for (int i = 0; i < 21; ++i) EXPECT_FALSE(engine.process(old, 1000, d));
  EXPECT_EQ(engine.counters().out_of_order, 21u);
  ASSERT_TRUE(engine.process(sample(1, k++, rng), 1000, d));
  EXPECT_EQ(d.state, DetectionState::kNominal);
  EXPECT_EQ(engine.counters().resets, 0u);

  // A forged sample a day ahead: a gap, so the window restarts there...
  ImuIn forged = sample(1, k, rng);
  forged.stamp_ns += 86'400'000'000'000ull;
  ASSERT_TRUE(engine.process(forged, 1000, d));
  EXPECT_EQ(d.state, DetectionState::kWarmingUp);
  // ... and the real stream, behind it, restarts it at its 8th sample.
  for (int i = 1; i < o.restart_after; ++i) EXPECT_FALSE(engine.process(sample(1, k++, rng), 1000, d)) << i;
  EXPECT_EQ(engine.counters().out_of_order, 21u + std::uint64_t(o.restart_after - 1));
  ASSERT_TRUE(engine.process(sample(1, k++, rng), 1000, d));
  EXPECT_EQ(engine.counters().stream_restarts, 1u);
  EXPECT_EQ(engine.counters().resets, 2u);  // the gap to the forged sample, and this
  for (int i = 1; i < rf; ++i) ASSERT_TRUE(engine.process(sample(1, k++, rng), 1000, d));
  EXPECT_EQ(d.state, DetectionState::kNominal);

  // A plant restarted: the same vehicle from seq 0 and stamp 2 ms again.
  for (std::uint64_t j = 0; j + 1 < std::uint64_t(o.restart_after); ++j)
    EXPECT_FALSE(engine.process(sample(1, j, rng), 1000, d));
  ASSERT_TRUE(engine.process(sample(1, std::uint64_t(o.restart_after) - 1, rng), 1000, d));
  EXPECT_EQ(d.state, DetectionState::kWarmingUp);
  EXPECT_EQ(engine.counters().stream_restarts, 2u);
  const std::uint64_t lost = engine.counters().lost_upstream;
  for (std::uint64_t j = std::uint64_t(o.restart_after); j < std::uint64_t(o.restart_after + rf); ++j)
    ASSERT_TRUE(engine.process(sample(1, j, rng), 1000, d));
  EXPECT_EQ(d.state, DetectionState::kNominal);
  EXPECT_EQ(engine.counters().lost_upstream, lost);  // its seqs count from the restart on
}

TEST(Engine, StrideThinsTheDetectionsNotTheWindow) {
  const model::ModelFile m = small_model();
  EngineOptions o;
  o.stride = 4;
  Engine every(m, "small.rgm", EngineOptions{}), thinned(m, "small.rgm", o);
  std::mt19937_64 rng(4);
  DetectionRecord a, b;
  int published = 0;
  for (std::uint64_t k = 0; k < 200; ++k) {
    const ImuIn s = sample(3, k, rng);
    ASSERT_TRUE(every.process(s, 0, a));
    if (thinned.process(s, 0, b)) {
      ++published;
      EXPECT_EQ(a.probabilities, b.probabilities);
    }
  }
  EXPECT_EQ(published, 50);
}

TEST(Engine, RefusesModelsThatCannotServeTheStream) {
  const auto refused = [](const model::ModelFile& m, const EngineOptions& o, const std::string& what) {
    try {
      Engine e(m, "m.rgm", o);
      ADD_FAILURE() << "accepted; expected " << what;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("m.rgm: " + what), std::string::npos) << e.what();
    }
  };
  EngineOptions fast;
  fast.imu_rate_hz = 1000;
  refused(small_model(), fast, "trained on IMU samples at 500");
  // Both rates, where the stream's came from, and what to run instead.
  refused(small_model(), fast,
          "trained on IMU samples at 500.000000 Hz; the stream is at 1000.000000 Hz (--imu-rate): make one at 1000 "
          "Hz: copy config/campaigns/default.yaml with imu_rate: 1000");
  EngineOptions px4;
  px4.imu_rate_hz = 250;
  px4.source = Source::kPx4;
  px4.rate_origin = "measured over the first 65 samples of vehicle 1";
  refused(small_model(), px4,
          "trained on IMU samples at 500.000000 Hz; the stream is at 250.000000 Hz (measured over the first 65 "
          "samples of vehicle 1): make one: rotorguard-campaign --preset px4 --seed 1 --out px4.sqlite, then "
          "rotorguard-train --data px4.sqlite --preset px4-250 --out px4-250.rgm, and run it with --model px4-250.rgm");
  px4.rate_remedy = "run the shipped model for 250 Hz instead: --model config/models/px4-250.rgm";
  refused(small_model(), px4,
          "trained on IMU samples at 500.000000 Hz; the stream is at 250.000000 Hz (measured over the first 65 "
          "samples of vehicle 1): run the shipped model for 250 Hz instead: --model config/models/px4-250.rgm");
  refused(small_model(3, false), EngineOptions{}, "the network cannot run sample by sample: layer 1 global_avg_pool");
  model::ModelFile rows = small_model();
  rows.input_kind = model::kPaperRows;
  refused(rows, EngineOptions{}, "a 'paper_rows' model");
  EngineOptions long_wait;
  long_wait.command_wait = Engine::kMaxCommandWait + 1;
  refused(small_model(3, true, true, 500, 0, true), long_wait, "--command-wait 33 is not 0-32 samples");
}

// ---- Models that read the motor commands (u1..u4).

// The command of step j (of the controller's period, `every` IMU samples):
// stamped with the IMU sample it answers, values that change each step.
CommandIn command_of(std::uint32_t v, std::uint64_t j, int every) {
  CommandIn c;
  c.vehicle_id = v;
  c.stamp_ns = (j * std::uint64_t(every) + 1) * 2'000'000;  // sample j * every's stamp
  for (int k = 0; k < 4; ++k) c.u[k] = 0.5f + 0.3f * float(std::sin(0.07 * double(j) + k + v));
  return c;
}

// Each sample is classified with the newest command stamped at or before it
// (0 before the first), as the training windows pair them (dataset.cpp),
// whether the commands come after the samples they answer (rotorguard's
// controller), a step later still, or before them (PX4's actuator_motors
// beside sensor_combined), and at the IMU's rate or half of it: the
// detections are the full-window network's on those columns, and the same
// in every order.
TEST(Engine, MotorCommandsPairEachSampleWithTheNewestCommandAtOrBeforeIt) {
  const model::ModelFile m = small_model(4, true, true, 500, 0, true);
  ASSERT_EQ(m.channels, 14);
  auto net = model::network_of(m, "small.rgm");
  for (const int every : {1, 2}) {
    std::map<std::uint64_t, std::vector<float>> first_order;  // stamp -> probabilities, the first order's
    for (const int order : {0, 1, 2}) {  // commands after their sample, one sample later, before it
      SCOPED_TRACE("a command every " + std::to_string(every) + " samples, order " + std::to_string(order));
      Engine engine(m, "small.rgm", EngineOptions{});
      std::mt19937_64 rng(6);
      std::vector<ImuIn> samples;
      for (std::uint64_t k = 0; k < 200; ++k) samples.push_back(sample(1, k, rng));
      // Arrival order: sample k, then the command stamped with it (order 0),
      // or after sample k + 1 (order 1), or before sample k (order 2); the
      // first command answers sample 3 (samples 0-2 have none: 0s).
      std::vector<std::pair<int, std::uint64_t>> events;  // (0 sample / 1 command, index)
      const auto has_command = [&](std::uint64_t k) { return k >= 3 && k % std::uint64_t(every) == 0; };
      for (std::uint64_t k = 0; k < 200; ++k) {
        if (order == 2 && has_command(k)) events.push_back({1, k});
        events.push_back({0, k});
        if (order == 0 && has_command(k)) events.push_back({1, k});
        if (order == 1 && k >= 1 && has_command(k - 1)) events.push_back({1, k - 1});
      }
      if (order == 1 && has_command(199)) events.push_back({1, 199});
      std::vector<std::vector<float>> columns;
      std::vector<float> last_raw(6), window(14 * kWindow), full(21);
      float u[4] = {0, 0, 0, 0};
      for (std::uint64_t k = 0; k < 200; ++k) {
        if (has_command(k)) {
          const CommandIn c = command_of(1, k / std::uint64_t(every), every);
          ASSERT_EQ(c.stamp_ns, samples[k].stamp_ns);
          std::copy(c.u, c.u + 4, u);
        }
        float x[14];
        for (int i = 0; i < 3; ++i) x[i] = float(samples[k].gyro[i]), x[3 + i] = float(samples[k].force[i]);
        dataset::vibration_products(x, k == 0 ? x : last_raw.data(), x + 6);
        std::copy(x, x + 6, last_raw.begin());
        std::copy(u, u + 4, x + 10);
        std::vector<float> col(14);
        for (int c = 0; c < 14; ++c) col[std::size_t(c)] = (x[c] - m.mean[std::size_t(c)]) / m.stddev[std::size_t(c)];
        columns.push_back(col);
      }
      std::vector<std::uint64_t> stamps;
      int compared = 0;
      double worst = 0;
      const auto check = [&](const DetectionRecord& d) {
        stamps.push_back(d.stamp_ns);
        const std::uint64_t k = d.stamp_ns / 2'000'000 - 1;
        if (d.state == DetectionState::kWarmingUp || k + 1 < std::uint64_t(kWindow)) return;
        for (int c = 0; c < 14; ++c)
          for (int t = 0; t < kWindow; ++t) window[std::size_t(c) * kWindow + t] = columns[k + 1 - kWindow + t][std::size_t(c)];
        net->predict(window.data(), full.data());
        for (int j = 0; j < 21; ++j)
          worst = std::max(worst, double(std::abs(full[std::size_t(j)] - d.probabilities[std::size_t(j)])));
        std::vector<float> p(d.probabilities.begin(), d.probabilities.begin() + 21);
        if (order == 0) first_order[d.stamp_ns] = p;
        else EXPECT_EQ(first_order.at(d.stamp_ns), p);
        ++compared;
      };
      DetectionRecord d;
      bool published = false;
      for (const auto& [kind, k] : events) {
        if (kind == 0) {
          EXPECT_FALSE(engine.process(samples[k], 0, d)) << "a commands model's sample waits for release()";
        } else {
          EXPECT_TRUE(engine.command(command_of(1, k / std::uint64_t(every), every), 0));
        }
        while (engine.release(0, d, published)) {
          if (published) check(d);
        }
      }
      // In stamp order, each once; the samples after the last command still wait.
      EXPECT_TRUE(std::is_sorted(stamps.begin(), stamps.end()));
      EXPECT_EQ(std::adjacent_find(stamps.begin(), stamps.end()), stamps.end());
      const std::uint64_t last_answered = every == 1 ? 199 : 198;
      EXPECT_EQ(stamps.back(), samples[last_answered].stamp_ns);
      EXPECT_GT(compared, 100);
      EXPECT_LT(worst, 1e-5);
      EXPECT_EQ(engine.counters().commands_late, 0u);
      EXPECT_EQ(engine.counters().commands, (every == 1 ? 197u : 98u));
    }
  }
}

// Commands that stop coming: command_wait samples wait, then each goes on
// with the newest command held, counted as late; a stale command (not after
// the vehicle's newest) is dropped and counted; commands far ahead are held
// back (command_ahead); without commands the engine releases nothing.
TEST(Engine, SamplesWhoseCommandNeverComesGoOnAfterTheWaitWithTheNewestHeld) {
  const model::ModelFile m = small_model(4, true, true, 500, 0, true);
  EngineOptions o;
  o.command_wait = 5;
  Engine engine(m, "small.rgm", o);
  std::mt19937_64 rng(7);
  DetectionRecord d;
  bool published = false;
  int out = 0;
  for (std::uint64_t k = 0; k < 100; ++k) {
    engine.process(sample(1, k, rng), 0, d);
    if (k < 50) engine.command(command_of(1, k, 1), 0);
    while (engine.release(0, d, published)) out += published;
  }
  EXPECT_EQ(out, 100 - 5);  // the last five wait
  EXPECT_EQ(engine.counters().commands, 50u);
  EXPECT_EQ(engine.counters().commands_late, 45u);
  EXPECT_TRUE(engine.command(command_of(1, 10, 1), 0));
  EXPECT_EQ(engine.counters().commands_stale, 1u);

  // The stream ends with those five waiting (a crash, the end of a run):
  // flush() classifies them once their vehicle has been silent for the time
  // given (or at once for 0), each with the newest command held, counted
  // late; the vehicle is as silent as before, and forget_silent forgets it.
  const std::int64_t silent = 5'000'000'000;
  EXPECT_FALSE(engine.flush(silent - 1, silent, d, published)) << "heard within the time given";
  std::vector<std::uint64_t> flushed;
  while (engine.flush(silent, silent, d, published)) {
    EXPECT_TRUE(published);
    flushed.push_back(engine.released().stamp_ns);
  }
  // Samples 95-99, stamped (k + 1) x 2 ms.
  EXPECT_EQ(flushed, (std::vector<std::uint64_t>{192'000'000, 194'000'000, 196'000'000, 198'000'000, 200'000'000}));
  EXPECT_EQ(engine.counters().commands_late, 50u);
  EXPECT_EQ(engine.counters().commands_flushed, 5u);
  EXPECT_FALSE(engine.flush(silent, 0, d, published)) << "nothing waits any more";
  EXPECT_FALSE(engine.release(silent, d, published));
  EXPECT_EQ(engine.forget_silent(silent + 1, silent), 1);
  // At the end (silent_ns 0) a vehicle heard a moment ago is flushed too.
  Engine ending(m, "small.rgm", o);
  for (std::uint64_t k = 0; k < 3; ++k) ending.process(sample(4, k, rng), 7, d);
  int ended = 0;
  while (ending.flush(7, 0, d, published)) ended += published;
  EXPECT_EQ(ended, 3);
  EXPECT_EQ(ending.counters().commands_late, 3u);
  EXPECT_EQ(ending.counters().samples, 3u);

  // The commands gone back in time (a restarted plant): restart_after of them
  // in a row restart the history; the samples of the new stream then meet
  // their own commands again.
  EngineOptions ro;
  ro.command_wait = 5;
  Engine restarted(m, "small.rgm", ro);
  int late_before = 0;
  for (int pass = 0; pass < 2; ++pass) {
    for (std::uint64_t k = 0; k < 100; ++k) {
      restarted.process(sample(1, k, rng), 0, d);
      restarted.command(command_of(1, k, 1), 0);
      while (restarted.release(0, d, published)) {
      }
    }
    if (pass == 0) late_before = int(restarted.counters().commands_late);
  }
  EXPECT_EQ(late_before, 0);
  EXPECT_EQ(restarted.counters().command_restarts, 1u);
  EXPECT_EQ(restarted.counters().commands_stale, std::uint64_t(ro.restart_after - 1));
  // The restart costs the samples that came before it was seen.
  EXPECT_LE(restarted.counters().commands_late, std::uint64_t(ro.restart_after + ro.command_wait));
  EXPECT_EQ(restarted.counters().stream_restarts, 1u);

  // Commands far ahead of the IMU (its samples queued, or repaired by a
  // reliable reader): held back once the history could lose one a sample
  // needs, while the stream is alive (200 ms).
  Engine ahead(m, "small.rgm", o);
  ahead.process(sample(2, 0, rng), 0, d);
  while (ahead.release(0, d, published)) {
  }
  int taken = 0;
  for (std::uint64_t j = 1; j < 100 && !ahead.command_ahead(command_of(2, j, 1), 1'000'000); ++j, ++taken) {
    ahead.command(command_of(2, j, 1), 1'000'000);
  }
  EXPECT_EQ(taken, Engine::kCommandHistory - 1);
  EXPECT_FALSE(ahead.command_ahead(command_of(2, 100, 1), 201'000'001)) << "a stream silent 200 ms holds nothing back";
  EXPECT_FALSE(ahead.command_ahead(command_of(3, 1, 1), 0)) << "an unknown vehicle";

  const model::ModelFile imu_only = small_model();
  Engine plain(imu_only, "small.rgm", EngineOptions{});
  EXPECT_FALSE(plain.reads_commands());
  EXPECT_TRUE(plain.process(sample(1, 0, rng), 0, d));
  EXPECT_FALSE(plain.release(0, d, published));
  EXPECT_FALSE(plain.command(command_of(1, 0, 1), 0));
}

// A few samples lost in between: filled in on the straight line between the
// samples either side, so the window goes on (no warm-up) and says what it
// says when those samples arrive; beyond fill_max the window restarts.
TEST(Engine, AFewMissingSamplesAreFilledInAndMoreRestartTheWindow) {
  const model::ModelFile m = small_model();
  EngineOptions o;
  o.max_vehicles = 2;
  o.fill_max = 8;
  Engine lossy(m, "small.rgm", o), whole(m, "small.rgm", o);
  std::mt19937_64 rng(11);
  DetectionRecord a, b;
  std::uint64_t k = 0;
  ImuIn last;
  for (; k < 80; ++k) {
    last = sample(1, k, rng);
    ASSERT_TRUE(lossy.process(last, 1000, a));
    ASSERT_TRUE(whole.process(last, 1000, b));
  }
  // Three lost: `whole` gets them, on the line from the last to the next.
  k += 3;
  const ImuIn next = sample(1, k, rng);
  for (std::uint64_t j = 1; j <= 3; ++j) {
    const float f = float(j) / 4.0f;
    ImuIn mid = last;
    mid.seq = last.seq + j;
    mid.stamp_ns = last.stamp_ns + j * 2'000'000;
    for (int i = 0; i < 3; ++i) {
      const float g0 = float(last.gyro[i]), g1 = float(next.gyro[i]), a0 = float(last.force[i]), a1 = float(next.force[i]);
      mid.gyro[i] = g0 + f * (g1 - g0);
      mid.force[i] = a0 + f * (a1 - a0);
    }
    ASSERT_TRUE(whole.process(mid, 1000, b));
  }
  for (int i = 0; i < 20; ++i, ++k) {
    const ImuIn s = i == 0 ? next : sample(1, k, rng);
    ASSERT_TRUE(lossy.process(s, 1000, a));
    ASSERT_TRUE(whole.process(s, 1000, b));
    EXPECT_EQ(a.state, DetectionState::kNominal);
    for (std::size_t c = 0; c < a.probabilities.size(); ++c)
      EXPECT_NEAR(a.probabilities[c], b.probabilities[c], 1e-5) << "sample " << k << " class " << c;
  }
  EXPECT_EQ(lossy.counters().filled, 3u);
  EXPECT_EQ(lossy.counters().resets, 0u);
  EXPECT_EQ(lossy.counters().lost_upstream, 3u);
  // Nine lost (fill_max 8): a restart.
  k += 9;
  ASSERT_TRUE(lossy.process(sample(1, k, rng), 1000, a));
  EXPECT_EQ(a.state, DetectionState::kWarmingUp);
  EXPECT_EQ(lossy.counters().resets, 1u);
  EXPECT_EQ(lossy.counters().filled, 3u);
}

// The consumer's per-sample path: no heap allocation once the engine is made,
// whatever the samples (good, bad, gaps, new and forgotten vehicles).
TEST(Engine, ProcessAllocatesNothing) {
  if (!ROTORGUARD_COUNT_ALLOCATIONS) GTEST_SKIP() << "sanitizer build";
  const model::ModelFile m = small_model();
  EngineOptions o;
  o.max_vehicles = 3;
  Engine engine(m, "small.rgm", o);
  std::mt19937_64 rng(9);
  std::vector<ImuIn> samples;
  StatusRecord status;
  int statuses = 0;
  for (std::uint64_t k = 0; k < 400; ++k) {
    for (std::uint32_t v = 1; v <= 4; ++v) {  // four vehicles, three slots
      ImuIn s = sample(v, k + (k > 200 ? 10 : 0), rng);  // a gap at 200
      if (k % 97 == 5) s.gyro[2] = std::numeric_limits<double>::quiet_NaN();
      samples.push_back(s);
      if (k % 89 == 7) samples.push_back(s);  // a duplicate
    }
  }
  DetectionRecord d;
  int published = 0;
  const long n = testing::allocations_in([&] {
    std::int64_t now = 0;
    for (const ImuIn& s : samples) {
      published += engine.process(s, now += 500'000, d);
      statuses += engine.fault_status(status);
    }
    engine.forget_silent(now + 10'000'000'000, 1'000'000'000);
  });
  EXPECT_EQ(n, 0);
  EXPECT_GT(published, 1000);
  EXPECT_GT(statuses, 10);
  EXPECT_GT(engine.counters().no_slot, 0u);
  EXPECT_GT(engine.counters().duplicate, 0u);
  EXPECT_GT(engine.counters().non_finite, 0u);
  EXPECT_EQ(engine.counters().forgotten, 3u);
}

// The same for a model that reads the motor commands: samples, commands,
// releases, late samples and forgotten vehicles allocate nothing.
TEST(Engine, TheCommandsPathAllocatesNothing) {
  if (!ROTORGUARD_COUNT_ALLOCATIONS) GTEST_SKIP() << "sanitizer build";
  const model::ModelFile m = small_model(4, true, true, 500, 0, true);
  EngineOptions o;
  o.max_vehicles = 3;
  Engine engine(m, "small.rgm", o);
  std::mt19937_64 rng(9);
  std::vector<ImuIn> samples;
  for (std::uint64_t k = 0; k < 300; ++k)
    for (std::uint32_t v = 1; v <= 4; ++v) samples.push_back(sample(v, k, rng));
  DetectionRecord d;
  StatusRecord status;
  int published = 0;
  const long n = testing::allocations_in([&] {
    std::int64_t now = 0;
    bool out = false;
    for (const ImuIn& s : samples) {
      engine.process(s, now += 500'000, d);
      if (s.seq < 200 || s.vehicle_id != 2) engine.command(command_of(s.vehicle_id, s.seq, 1), now);
      while (engine.release(now, d, out)) {
        published += out;
        engine.fault_status(status);
      }
    }
    while (engine.flush(now + 10'000'000'000, 1'000'000'000, d, out)) {
      published += out;
      engine.fault_status(status);
    }
    engine.forget_silent(now + 10'000'000'000, 1'000'000'000);
  });
  EXPECT_EQ(n, 0);
  EXPECT_GT(published, 800);
  EXPECT_GT(engine.counters().commands_late, 0u);
  EXPECT_GT(engine.counters().no_slot, 0u);
  EXPECT_EQ(engine.counters().forgotten, 3u);
}

// ---- Streams of autopilots (PX4, ArduPilot): clocks, spacing, clipping.

// Sample k of a stream stamped at `stamp_ns`, the signal of sample() (so that
// two streams with other stamps carry the same values).
ImuIn sample_at(std::uint32_t v, std::uint64_t k, std::uint64_t stamp_ns, std::mt19937_64& rng) {
  ImuIn s = sample(v, k, rng);
  s.stamp_ns = stamp_ns;
  return s;
}

// PX4 stamps in microseconds since boot, from wherever the autopilot was when
// the service started (here 1234.5678 s after boot), and ArduPilot's UTC:
// the same samples give the same detections and the same alarm as the same
// stream stamped from 2 ms: only a vehicle's differences count.
TEST(Engine, StampsOnAnyClockFromAnyStartGiveTheSameDetections) {
  const model::ModelFile m = small_model();
  Engine grid(m, "small.rgm", EngineOptions{}), boot(m, "small.rgm", EngineOptions{}), utc(m, "small.rgm", EngineOptions{});
  std::mt19937_64 a(21), b(21), c(21);
  const std::uint64_t boot0 = 1'234'567'800'000ull, utc0 = 1'767'225'600'000'000'000ull;
  DetectionRecord x, y, z;
  StatusRecord fx, fy;
  for (std::uint64_t k = 0; k < 300; ++k) {
    ASSERT_TRUE(grid.process(sample(1, k, a), 0, x));
    ASSERT_TRUE(boot.process(sample_at(1, k, boot0 + k * 2'000'000, b), 0, y));
    ASSERT_TRUE(utc.process(sample_at(1, k, utc0 + k * 2'000'000, c), 0, z));
    EXPECT_EQ(x.probabilities, y.probabilities) << k;
    EXPECT_EQ(x.probabilities, z.probabilities) << k;
    EXPECT_EQ(x.state, y.state);
    EXPECT_EQ(y.stamp_ns, boot0 + k * 2'000'000);  // PX4's clock kept: us x 1000
    ASSERT_EQ(grid.fault_status(fx), boot.fault_status(fy)) << k;
  }
  EXPECT_EQ(fy.timestamp, fy.stamp_ns / 1000);  // PX4's microseconds again
  for (const Engine* e : {&grid, &boot, &utc}) {
    EXPECT_EQ(e->counters().resets, 0u);
    EXPECT_EQ(e->counters().filled, 0u);
  }
}

// A 250 Hz stream (PX4's IMU_INTEG_RATE 250, sensor_combined forwarded at
// 250) with a 250 Hz model: a lost sample is an 8 ms step, two periods, one
// sample missing: filled in (fill_max 2, the foreign sources' default), no
// restart; what the window says afterwards is what it says with that sample
// on the line between its neighbours. Three lost in a row restart it.
TEST(Engine, A250HzStreamsOccasional8msStepIsOneSampleFilledIn) {
  const model::ModelFile m = small_model(3, true, true, 250);
  EngineOptions o;
  o.imu_rate_hz = 250;
  o.fill_max = 2;
  Engine lossy(m, "px4-250.rgm", o), whole(m, "px4-250.rgm", o);
  std::mt19937_64 rng(31);
  const std::uint64_t t0 = 77'000'000'000ull, period = 4'000'000;
  DetectionRecord a, b;
  std::vector<ImuIn> s;
  for (std::uint64_t k = 0; k < 200; ++k) s.push_back(sample_at(1, k, t0 + k * period, rng));
  for (std::uint64_t k = 0; k < 200; ++k) {
    ImuIn x = s[k];
    if (k % 25 == 12) {  // lost: `whole` gets the straight line between its neighbours
      for (int i = 0; i < 3; ++i) {
        x.gyro[i] = double(float(s[k - 1].gyro[i]) + 0.5f * (float(s[k + 1].gyro[i]) - float(s[k - 1].gyro[i])));
        x.force[i] = double(float(s[k - 1].force[i]) + 0.5f * (float(s[k + 1].force[i]) - float(s[k - 1].force[i])));
      }
      ASSERT_TRUE(whole.process(x, 0, b));
      continue;
    }
    ASSERT_TRUE(lossy.process(x, 0, a));
    ASSERT_TRUE(whole.process(x, 0, b));
    for (std::size_t c = 0; c < 21; ++c) ASSERT_NEAR(a.probabilities[c], b.probabilities[c], 1e-5) << k;
    EXPECT_EQ(a.state, b.state);
  }
  EXPECT_EQ(lossy.counters().filled, 8u);
  EXPECT_EQ(lossy.counters().resets, 0u);
  EXPECT_EQ(lossy.counters().lost_upstream, 8u);  // their seqs jumped
  // 16 ms: three missing, beyond fill_max: the window restarts.
  ASSERT_TRUE(lossy.process(sample_at(1, 204, t0 + 203 * period, rng), 0, a));
  EXPECT_EQ(a.state, DetectionState::kWarmingUp);
  EXPECT_EQ(lossy.counters().resets, 1u);
}

// PX4's stock uXRCE-DDS rate limit (100 Hz) on a 250 Hz sensor_combined
// forwards the newest sample every 10 ms: stamps step 8 and 12 ms. With a
// model of 100 Hz (px4-100.rgm, trained on that pattern) each step is one
// step: 0.8 and 1.2 periods round to one, nothing filled, nothing restarted,
// one detection per sample, and the window says what the same samples on a
// 10 ms grid make it say. Jitter up to 14 ms (1.4 periods) is still one step.
TEST(Engine, PX4s8And12msStepsAt100HzAreOneStepEach) {
  const model::ModelFile m = small_model(3, true, true, 100);
  EngineOptions o;
  o.imu_rate_hz = 100;
  o.fill_max = 2;
  Engine px4(m, "px4-100.rgm", o), grid(m, "px4-100.rgm", o);
  std::mt19937_64 a(41), b(41);
  std::uint64_t t = 5'000'000'000ull;
  DetectionRecord x, y;
  int published = 0;
  for (std::uint64_t k = 0; k < 300; ++k) {
    t += k == 150 ? 14'000'000 : k % 2 ? 12'000'000 : 8'000'000;
    published += px4.process(sample_at(2, k, t, a), 0, x);
    ASSERT_TRUE(grid.process(sample_at(2, k, 5'000'000'000ull + k * 10'000'000, b), 0, y));
    EXPECT_EQ(x.probabilities, y.probabilities) << k;
  }
  EXPECT_EQ(published, 300);
  EXPECT_EQ(px4.counters().filled, 0u);
  EXPECT_EQ(px4.counters().resets, 0u);
  EXPECT_EQ(px4.counters().detections, 300u);
  EXPECT_NE(x.state, DetectionState::kWarmingUp);
}

// ArduPilot's AP_DDS: 6 ms (its strict 5 ms gate on a 1 ms loop), sometimes
// 7 ms; a 12-13 ms step is one sample missing (filled in).
TEST(Engine, ArdupilotsJitteredSixMsSteps) {
  const model::ModelFile m = small_model(3, true, true, 1000.0 / 6.0);
  EngineOptions o;
  o.imu_rate_hz = 1000.0 / 6.0;
  o.fill_max = 2;
  Engine ap(m, "ardupilot.rgm", o);
  std::mt19937_64 rng(51);
  std::uint64_t t = 1'767'225'600'000'000'000ull;
  DetectionRecord d;
  for (std::uint64_t k = 0; k < 200; ++k) {
    t += k % 7 == 3 ? 7'000'000 : 6'000'000;
    if (k == 100) t += 6'000'000;  // one lost: a 12 ms step
    ASSERT_TRUE(ap.process(sample_at(1, k, t, rng), 0, d));
  }
  EXPECT_EQ(ap.counters().filled, 1u);
  EXPECT_EQ(ap.counters().resets, 0u);
  EXPECT_NE(d.state, DetectionState::kWarmingUp);
}

// A gyro clips at its range (2000 deg/s = 34.9 rad/s): PX4 holds the sample
// at the range and flags it (gyro_clipping), and so does its estimator. The
// engine keeps it as it is and counts it; the window says what the same
// value unflagged makes it say. A value beyond the sensor's range cannot come
// from the sensor: dropped as implausible, as before.
TEST(Engine, ClippedSamplesAreKeptAtTheRangeAndCounted) {
  const model::ModelFile m = small_model();
  Engine flagged(m, "small.rgm", EngineOptions{}), plain(m, "small.rgm", EngineOptions{});
  std::mt19937_64 a(61), b(61);
  const double range = 2000.0 * 3.14159265358979323846 / 180.0;
  DetectionRecord x, y;
  int clipped = 0;
  for (std::uint64_t k = 0; k < 200; ++k) {
    ImuIn s = sample(1, k, a), t = sample(1, k, b);
    if (k >= 120 && k < 140) {  // a spin beyond the range, as the sensor reports it
      s.gyro[2] = t.gyro[2] = range;
      s.clipped = 4 << kGyroClippedShift;  // CLIPPING_Z
      ++clipped;
    }
    ASSERT_TRUE(flagged.process(s, 0, x));
    ASSERT_TRUE(plain.process(t, 0, y));
    EXPECT_EQ(x.probabilities, y.probabilities) << k;
  }
  EXPECT_EQ(flagged.counters().clipped, std::uint64_t(clipped));
  EXPECT_EQ(plain.counters().clipped, 0u);
  EXPECT_EQ(flagged.counters().implausible, 0u);
  ImuIn beyond = sample(1, 200, a);
  beyond.gyro[0] = 40.0;  // beyond the 35 rad/s the engine accepts
  beyond.clipped = 1;
  EXPECT_FALSE(flagged.process(beyond, 0, x));
  EXPECT_EQ(flagged.counters().implausible, 1u);
  EXPECT_EQ(flagged.counters().clipped, std::uint64_t(clipped));
}

// The StatusRecord: one when the debounced state changes (warming up ->
// nominal -> alarm), one every status_period_ms of stream time otherwise;
// an alarm sets its rotor's bit in PX4's motor_failure_mask (bit i: motor
// i+1) and its condition in rotor_condition; each rotor's confidence is the
// window's probability mass on that rotor's faults.
TEST(Engine, FaultStatusOnEveryChangeAndEvery100msOfStreamTime) {
  model::ModelFile m = small_model();
  // A bias on the last layer that names "rotor 3 failure" for every window.
  const int failure3 = labels::label_of(3, 5);
  ASSERT_EQ(m.parameter_shapes.back().second, std::vector<int>{21});  // the dense layer's bias, last
  m.parameters[m.parameters.size() - 21 + std::size_t(failure3)] += 50.0f;
  EngineOptions o;
  o.hold_ms = labels::kDefaultHoldMs;
  Engine engine(m, "small.rgm", o);
  std::mt19937_64 rng(71);
  DetectionRecord d;
  StatusRecord f;
  std::vector<StatusRecord> out;
  const std::uint64_t t0 = 3'000'000'000ull;
  for (std::uint64_t k = 0; k < 400; ++k) {
    ASSERT_TRUE(engine.process(sample_at(9, k, t0 + k * 2'000'000, rng), 0, d));
    if (engine.fault_status(f)) out.push_back(f);
    EXPECT_FALSE(engine.fault_status(f));  // handed out once
  }
  ASSERT_GE(out.size(), 4u);
  EXPECT_EQ(out[0].state, DetectionState::kWarmingUp);
  EXPECT_TRUE(out[0].changed);
  EXPECT_EQ(out[0].stamp_ns, t0);
  EXPECT_EQ(out[0].timestamp, t0 / 1000);
  EXPECT_EQ(out[0].motor_failure_mask, 0);
  const int rf = engine.receptive_field();
  std::size_t alarm = 0;
  for (std::size_t i = 1; i < out.size(); ++i) {
    const StatusRecord& s = out[i];
    const std::uint64_t since = s.stamp_ns - out[i - 1].stamp_ns;
    if (s.changed) {
      EXPECT_NE(int(s.state) * 64 + s.alarm_rotor, int(out[i - 1].state) * 64 + out[i - 1].alarm_rotor);
    } else {
      EXPECT_EQ(since, 100'000'000u) << i;  // periodic: every 100 ms of stream time
      EXPECT_EQ(s.state, out[i - 1].state);
    }
    if (s.state == DetectionState::kAlarm && !alarm) alarm = i;
  }
  ASSERT_GT(alarm, 0u) << "no alarm";
  const StatusRecord& a = out[alarm];
  EXPECT_TRUE(a.changed);
  // The first window names rotor 3 failure at sample rf-1; its hold is failure's (30 ms).
  EXPECT_EQ(a.stamp_ns, t0 + std::uint64_t(rf - 1) * 2'000'000 + kFailureHoldNs);
  EXPECT_EQ(a.motor_failure_mask, 1 << 2);
  EXPECT_EQ(a.alarm_rotor, 3);
  EXPECT_EQ(a.alarm_condition, FaultCondition::kFailure);
  EXPECT_EQ(a.rotor_condition[2], FaultCondition::kFailure);
  EXPECT_EQ(a.rotor_condition[0], FaultCondition::kHover);
  EXPECT_GT(a.rotor_confidence[2], 0.99f);
  EXPECT_LT(a.rotor_confidence[0], 0.01f);
  EXPECT_EQ(out[1].state, DetectionState::kNominal);  // ready, before the hold
  EXPECT_EQ(out[1].stamp_ns, t0 + std::uint64_t(rf - 1) * 2'000'000);
}

// Per-rotor heads reach PX4's terms: each rotor's own condition, debounced as
// the labels are, sets its bit in motor_failure_mask and its rotor_condition,
// two rotors at once; the label (hover here) keeps the debounced state.
TEST(Engine, PerRotorHeadsPutTwoFailedMotorsInTheFaultStatus) {
  model::ModelFile m = small_model(3, true, true, 500, 4);
  const cnn::Heads h{21, 4};
  ASSERT_EQ(m.parameter_shapes.back().second, std::vector<int>{49});  // the dense layer's bias, last
  float* bias = m.parameters.data() + m.parameters.size() - 49;
  bias[0] += 50.0f;                                // every window: hover
  bias[h.rotor_condition(1) + 2] += 50.0f;         // rotor 2 abrupt
  bias[h.rotor_condition(3) + 5] += 50.0f;         // rotor 4 failure
  for (int r : {0, 2}) bias[h.rotor_condition(r)] += 50.0f;  // rotors 1 and 3 nominal
  EngineOptions o;
  o.hold_ms = labels::kDefaultHoldMs;  // 100 ms for abrupt, 30 for failure
  Engine engine(m, "heads.rgm", o);
  std::mt19937_64 rng(5);
  DetectionRecord d;
  StatusRecord f;
  std::vector<StatusRecord> out;
  const std::uint64_t t0 = 1'000'000'000ull;
  for (std::uint64_t k = 0; k < 300; ++k) {
    ASSERT_TRUE(engine.process(sample_at(2, k, t0 + k * 2'000'000, rng), 0, d));
    if (engine.fault_status(f)) out.push_back(f);
  }
  EXPECT_EQ(d.state, DetectionState::kNominal);
  EXPECT_EQ(d.condition, FaultCondition::kHover);
  EXPECT_EQ(d.rotor_conditions[1], FaultCondition::kAbrupt);
  EXPECT_EQ(d.rotor_conditions[3], FaultCondition::kFailure);
  const int rf = engine.receptive_field();
  const auto set = std::find_if(out.begin(), out.end(), [](const StatusRecord& s) { return s.motor_failure_mask != 0; });
  ASSERT_NE(set, out.end());
  EXPECT_TRUE(set->changed);
  // The first window says both at sample rf-1; rotor 4's failure holds 30 ms,
  // rotor 2's abrupt 100 ms.
  EXPECT_EQ(set->stamp_ns, t0 + std::uint64_t(rf - 1) * 2'000'000 + kFailureHoldNs);
  EXPECT_EQ(set->motor_failure_mask, 1 << 3);
  EXPECT_EQ(set->rotor_condition[3], FaultCondition::kFailure);
  EXPECT_EQ(set->state, DetectionState::kNominal);
  for (auto it = out.begin(); it != set; ++it) EXPECT_EQ(it->motor_failure_mask, 0);
  const auto both = std::find_if(set, out.end(), [](const StatusRecord& s) { return s.motor_failure_mask != (1 << 3); });
  ASSERT_NE(both, out.end());
  EXPECT_TRUE(both->changed);
  EXPECT_EQ(both->stamp_ns, t0 + std::uint64_t(rf - 1) * 2'000'000 + 100'000'000);
  EXPECT_EQ(both->motor_failure_mask, (1 << 1) | (1 << 3));
  EXPECT_EQ(both->rotor_condition[1], FaultCondition::kAbrupt);
  EXPECT_EQ(both->rotor_condition[3], FaultCondition::kFailure);
  EXPECT_EQ(both->rotor_condition[0], FaultCondition::kHover);
  EXPECT_EQ(out.back().motor_failure_mask, (1 << 1) | (1 << 3));
}

// The arm gate: a vehicle reported on the ground is classified but never
// alarms (GROUNDED), is armed arm_after_takeoff_ms after its take-off, and is
// held off again once it lands; one never reported alarms as before.
TEST(Engine, AlarmsOnlyInTheAirFromTheSettleTimeAfterATakeoff) {
  model::ModelFile m = small_model();
  const int failure3 = labels::label_of(3, 5);
  m.parameters[m.parameters.size() - 21 + std::size_t(failure3)] += 50.0f;  // every window: rotor 3 failure
  EngineOptions o;
  o.arm_after_takeoff_ms = 500;
  Engine engine(m, "small.rgm", o);
  std::mt19937_64 rng(5);
  const std::uint64_t t0 = 1'000'000'000ull, period = 2'000'000;
  // Vehicle 4 reported landed before its first sample (the slot is made then),
  // takes off at sample 300, lands at sample 900. Vehicle 6 is never reported.
  ASSERT_TRUE(engine.flight_phase(4, t0 - 1'000'000, false, 0));
  EXPECT_EQ(engine.vehicles(), 1);
  const std::uint64_t takeoff = t0 + 300 * period, landing = t0 + 900 * period;
  std::uint64_t first_alarm = 0, grounded = 0, alarm_after_landing = 0, first_alarm_6 = 0;
  DetectionRecord d;
  for (std::uint64_t k = 0; k < 1200; ++k) {
    const std::uint64_t t = t0 + k * period;
    if (t == takeoff) engine.flight_phase(4, t, true, 0);
    if (t == landing) engine.flight_phase(4, t, false, 0);
    if (k % 50 == 0 && t > takeoff && t < landing) engine.flight_phase(4, t, true, 0);  // PX4's repeats change nothing
    ASSERT_TRUE(engine.process(sample_at(4, k, t, rng), 0, d));
    if (d.state == DetectionState::kGrounded) {
      ++grounded;
      EXPECT_EQ(d.condition, FaultCondition::kFailure) << "classified all the same";
      EXPECT_EQ(d.alarm_condition, FaultCondition::kHover);
      EXPECT_TRUE(t < takeoff + 500'000'000 || t >= landing) << k;
    }
    if (d.state == DetectionState::kAlarm) {
      EXPECT_EQ(d.alarm_rotor, 3);
      if (!first_alarm) first_alarm = t;
      if (t >= landing) ++alarm_after_landing;
    }
    ASSERT_TRUE(engine.process(sample_at(6, k, t, rng), 0, d));
    if (d.state == DetectionState::kAlarm && !first_alarm_6) first_alarm_6 = t;
    EXPECT_NE(d.state, DetectionState::kGrounded);
  }
  // Armed 500 ms after the take-off; the failure then holds its 30 ms.
  EXPECT_EQ(first_alarm, takeoff + 500'000'000 + kFailureHoldNs);
  EXPECT_EQ(alarm_after_landing, 0u);
  EXPECT_EQ(first_alarm_6, t0 + std::uint64_t(engine.receptive_field() - 1) * period + kFailureHoldNs);
  const int rf = engine.receptive_field();
  // Samples 0..rf-2 warm up; then grounded until 250 samples after take-off, and from the landing on.
  EXPECT_EQ(grounded, std::uint64_t(300 + 250 - (rf - 1) + 300));
  EXPECT_EQ(engine.counters().grounded, grounded);
  EXPECT_EQ(engine.counters().phase_reports, 3u + 11u);
  EXPECT_EQ(engine.counters().resets, 0u) << "a slot a report made starts its window at the first sample";

  // --arm always: the same stream alarms on the ground.
  EngineOptions always = o;
  always.arm_in_air_only = false;
  Engine e2(m, "small.rgm", always);
  e2.flight_phase(4, t0, false, 0);
  std::uint64_t alarm = 0;
  for (std::uint64_t k = 0; k < 300 && !alarm; ++k) {
    ASSERT_TRUE(e2.process(sample_at(4, k, t0 + k * period, rng), 0, d));
    if (d.state == DetectionState::kAlarm) alarm = t0 + k * period;
  }
  EXPECT_EQ(alarm, t0 + std::uint64_t(rf - 1) * period + kFailureHoldNs);
}

// The gate alone.
TEST(ArmGate, UnknownIsArmedTheAirAfterTheSettleAndAFirstReportInTheAirAtOnce) {
  labels::ArmGate g;
  g.configure(true, 3000);
  EXPECT_TRUE(g.armed(0)) << "never reported: armed";
  g.report(1'000'000'000, false);
  EXPECT_FALSE(g.armed(2'000'000'000));
  g.report(5'000'000'000, true);
  EXPECT_FALSE(g.armed(7'999'999'999));
  EXPECT_TRUE(g.armed(8'000'000'000));
  g.report(9'000'000'000, true);  // a repeat does not restart the settle
  EXPECT_TRUE(g.armed(9'000'000'001));
  g.report(10'000'000'000, false);
  EXPECT_FALSE(g.armed(10'000'000'000));
  g.reset();
  g.report(20'000'000'000, true);  // first heard of in the air: it took off before anyone listened
  EXPECT_TRUE(g.armed(20'000'000'000));
  g.configure(false, 3000);
  g.report(1, false);
  EXPECT_TRUE(g.armed(2)) << "always armed";
}

// The debounced state alone: label sequences in, alarms out.
TEST(Debouncer, AlarmsOnceALabelHeldForItsConditionAndReleasesAfterHover) {
  Debouncer d;
  d.configure(labels::kDefaultHoldMs, 500);
  const int abrupt_r2 = labels::label_of(2, 2), stabilize_r3 = labels::label_of(3, 1);
  const std::uint64_t ms = 1'000'000;
  std::uint64_t t = 0;
  for (; t < 1000 * ms; t += 2 * ms) d.update(t, 0, 0);
  EXPECT_FALSE(d.alarm());
  const std::uint64_t onset = t;
  for (; t < onset + 100 * ms; t += 2 * ms) {
    d.update(t, abrupt_r2, 2);
    ASSERT_FALSE(d.alarm()) << (t - onset) / ms << " ms";
  }
  d.update(t, abrupt_r2, 2);  // 100 ms after the run's first window
  EXPECT_TRUE(d.alarm());
  EXPECT_EQ(d.alarm_label(), abrupt_r2);
  // Hover for less than the release, then a fault window: still the alarm.
  const std::uint64_t calm = t += 2 * ms;
  for (; t < calm + 400 * ms; t += 2 * ms) d.update(t, 0, 0);
  d.update(t, abrupt_r2, 2);
  EXPECT_TRUE(d.alarm());
  const std::uint64_t quiet = t += 2 * ms;
  for (; t <= quiet + 500 * ms; t += 2 * ms) d.update(t, 0, 0);
  EXPECT_FALSE(d.alarm());

  // Stabilize needs its own, longer hold; a run broken by one hover window starts over.
  const auto hold = static_cast<std::uint64_t>(labels::kDefaultHoldMs[0]) * ms;
  ASSERT_GT(hold, 100 * ms);
  const std::uint64_t s0 = t;
  for (; t < s0 + hold - 100 * ms; t += 2 * ms) d.update(t, stabilize_r3, 1);
  d.update(t, 0, 0);
  t += 2 * ms;
  const std::uint64_t s1 = t;
  for (; t < s1 + hold - ms; t += 2 * ms) {
    d.update(t, stabilize_r3, 1);
    ASSERT_FALSE(d.alarm());
  }
  t = s1 + hold;
  d.update(t, stabilize_r3, 1);
  EXPECT_TRUE(d.alarm());
  EXPECT_EQ(d.alarm_label(), stabilize_r3);
}

TEST(Debouncer, AShortHoldLaterInARunCanFireFirstAndTheMajorityNamesTheAlarm) {
  Debouncer d;
  d.configure({2000, 100, 100, 1000, 100}, 500);  // failure held 100 ms (the default: 30)
  const std::uint64_t ms = 1'000'000;
  const int stabilize = labels::label_of(1, 1), failure3 = labels::label_of(3, 5), failure4 = labels::label_of(4, 5);
  d.update(0, stabilize, 1);         // due at its hold (2000 ms)
  d.update(200 * ms, failure4, 5);   // due at 300 ms: earlier
  d.update(299 * ms, failure3, 5);
  EXPECT_FALSE(d.alarm());
  d.update(300 * ms, failure3, 5);
  EXPECT_TRUE(d.alarm());
  EXPECT_EQ(d.alarm_label(), failure3);  // two votes against one each
  d.update(302 * ms, failure4, 5);
  EXPECT_EQ(d.alarm_label(), failure3);  // a tie keeps the name
  d.update(304 * ms, failure4, 5);
  EXPECT_EQ(d.alarm_label(), failure4);
}

}  // namespace
}  // namespace rotorguard::inference
