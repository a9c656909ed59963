#include <gtest/gtest.h>

#include <atomic>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "cnn/loss.hpp"
#include "cnn/network.hpp"
#include "cnn/trainer.hpp"
#include "test_support.hpp"

namespace rotorguard::cnn {
namespace {

using test::random_dataset;
using test::random_values;

constexpr double kPi = 3.14159265358979323846;

// Class 0: 3 cycles per window, class 1: 7, random phase and amplitude 0.5..1.5,
// in white noise of amplitude 0.3 on channel 0; channel 1 is noise alone.
Dataset two_sines(std::size_t n, int window, std::uint64_t seed) {
  Dataset d;
  d.channels = 2;
  d.window = window;
  d.classes = 2;
  std::mt19937_64 rng(seed);
  for (std::size_t i = 0; i < n; ++i) {
    const int label = static_cast<int>(i % 2);
    const double cycles = label == 0 ? 3.0 : 7.0, phase = 2 * kPi * uniform01(rng), amplitude = 0.5 + uniform01(rng);
    for (int t = 0; t < window; ++t)
      d.x.push_back(float(amplitude * std::sin(2 * kPi * cycles * t / window + phase) + 0.3 * (2 * uniform01(rng) - 1)));
    for (int t = 0; t < window; ++t) d.x.push_back(float(0.3 * (2 * uniform01(rng) - 1)));
    d.y.push_back(label);
  }
  return d;
}

NetworkSpec tiny_spec() {
  return {LayerSpec::conv1d(8, 5), LayerSpec::relu(), LayerSpec::conv1d(8, 5, 2), LayerSpec::relu(),
          LayerSpec::global_avg_pool(), LayerSpec::dense()};
}

// Trains until the whole training set is right (at most 200 epochs).
double learn_two_sines(const OptimizerOptions& optimizer) {
  const Dataset data = two_sines(64, 64, 1);
  Network net(tiny_spec(), 2, 64, 2, 2);
  TrainerOptions options;
  options.batch_size = 16;
  options.epochs = 200;
  options.optimizer = optimizer;
  Trainer trainer(net, options);
  const Evaluation before = trainer.evaluate(data);
  const auto history = trainer.fit(data, [](const EpochReport& r) { return r.accuracy < 1.0; });
  EXPECT_LT(before.accuracy, 0.75);  // it had to learn: the initial network is at chance (0.5 here)
  EXPECT_LT(history.size(), 200u) << "never reached 100% within an epoch";
  return trainer.evaluate(data).accuracy;
}

TEST(Learning, SgdWithMomentumSeparatesTwoSineFrequencies) {
  EXPECT_EQ(learn_two_sines(OptimizerOptions::sgd(0.05f, 0.9f)), 1.0);
}

TEST(Learning, AdamSeparatesTwoSineFrequencies) {
  EXPECT_EQ(learn_two_sines(OptimizerOptions::adam(0.01f)), 1.0);
}

// Parameters after two epochs of 21-class noise (6 x 64 windows, batch 16, sample weights).
// on_demand: the windows come from Dataset::fill (the same values) instead of x.
std::vector<float> train_noise(int threads, std::uint64_t shuffle_seed, int shards = 4, bool on_demand = false) {
  Dataset data = random_dataset(100, 6, 64, 21, 3);  // 100: the last batch is short
  std::vector<float> held;
  if (on_demand) {
    held = std::move(data.x);
    data.x.clear();
    data.fill = [&held](std::size_t i, float* out) {
      std::copy(held.begin() + std::ptrdiff_t(i * 6 * 64), held.begin() + std::ptrdiff_t((i + 1) * 6 * 64), out);
    };
  }
  data.weight = random_values<float>(100, 4, 0.5);
  for (float& w : data.weight) w += 1.0f;
  Network net(test::representative_spec(), 6, 64, 21, 8);
  TrainerOptions options;
  options.batch_size = 16;
  options.epochs = 2;
  options.seed = shuffle_seed;
  options.threads = threads;
  options.shards = shards;
  options.optimizer = OptimizerOptions::adam(1e-3f);
  options.class_weights = random_values<float>(21, 5, 0.5);
  for (float& w : options.class_weights) w += 1.0f;
  Trainer trainer(net, options);
  trainer.fit(data);
  return net.flat_parameters();
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// Per-rotor heads learn beside the classes: the amplitude of each of four
// channels' sine is that rotor's effectiveness (0.2-1), a channel whose sine
// is at 7 cycles instead of 3 is that rotor's condition 2; the class is
// whether any rotor is in condition 2.
TEST(Learning, RotorHeadsLearnEachRotorsConditionAndEffectiveness) {
  const int window = 64;
  auto make = [&](std::size_t n, std::uint64_t seed) {
    Dataset d;
    d.channels = 4;
    d.window = window;
    d.classes = 2;
    std::mt19937_64 rng(seed);
    for (std::size_t i = 0; i < n; ++i) {
      RotorTruth t;
      int label = 0;
      for (int r = 0; r < 4; ++r) {
        const bool odd = uniform01(rng) < 0.3;
        const double e = 0.2 + 0.8 * uniform01(rng), phase = 2 * kPi * uniform01(rng);
        t.condition[std::size_t(r)] = odd ? 2 : 0;
        t.effectiveness[std::size_t(r)] = RotorTruth::quantise(e);
        label |= odd;
        for (int k = 0; k < window; ++k)
          d.x.push_back(float(t.effectiveness_of(r) * std::sin(2 * kPi * (odd ? 7 : 3) * k / window + phase)));
      }
      d.y.push_back(label);
      d.rotors.push_back(t);
    }
    return d;
  };
  const Dataset train = make(1024, 5), test = make(256, 6);
  TrainerOptions options;
  options.batch_size = 32;
  options.epochs = 60;
  options.rotor_heads = kMaxRotorHeads;
  options.effectiveness_weight = 4.0f;
  Network net({LayerSpec::conv1d(16, 9), LayerSpec::relu(), LayerSpec::conv1d(16, 9, 2), LayerSpec::relu(),
               LayerSpec::global_avg_pool(), LayerSpec::dense(32), LayerSpec::relu(), LayerSpec::dense()},
              4, window, 2 + 28, 3);
  Trainer trainer(net, options);
  const Evaluation before = trainer.evaluate(test);
  trainer.fit(train);
  const Evaluation after = trainer.evaluate(test);
  EXPECT_GT(before.effectiveness_mae, 0.15);
  EXPECT_LT(after.effectiveness_mae, 0.06);
  EXPECT_GT(after.rotor_accuracy, 0.97);
  EXPECT_GT(after.accuracy, 0.95);
  // predict_all: the classes' probabilities, then the heads' (activate()).
  const std::vector<float> all = trainer.predict_all(test);
  ASSERT_EQ(all.size(), test.size() * 30);
  double mae = 0;
  for (std::size_t i = 0; i < test.size(); ++i) {
    EXPECT_NEAR(all[i * 30] + all[i * 30 + 1], 1.0f, 1e-5f);
    for (int r = 0; r < 4; ++r) mae += std::abs(all[i * 30 + 26 + std::size_t(r)] - test.rotors[i].effectiveness_of(r));
  }
  EXPECT_NEAR(mae / double(test.size() * 4), after.effectiveness_mae, 1e-5);
  // A data set without rotor truth does not fit a trainer with heads.
  Dataset bare = test;
  bare.rotors.clear();
  EXPECT_THROW((void)trainer.evaluate(bare), std::invalid_argument);
}

TEST(Reproducibility, SameSeedAndThreadsGiveBitIdenticalParameters) {
  EXPECT_TRUE(same_bits(train_noise(2, 1), train_noise(2, 1)));
  EXPECT_TRUE(same_bits(train_noise(1, 1), train_noise(1, 1)));
}

TEST(Reproducibility, OneAndTwoThreadsGiveTheSameParameters) {
  // Gradients are summed per fixed shard, in shard order, whoever computes them.
  EXPECT_TRUE(same_bits(train_noise(1, 1), train_noise(2, 1)));
  EXPECT_TRUE(same_bits(train_noise(3, 1), train_noise(2, 1)));
}

// Windows made when a batch needs them train the same network as windows held.
TEST(Reproducibility, WindowsMadeOnDemandTrainTheSameParameters) {
  EXPECT_TRUE(same_bits(train_noise(2, 1), train_noise(2, 1, 4, true)));
  Dataset both = random_dataset(4, 6, 64, 21, 3);
  both.fill = [](std::size_t, float*) {};
  Network net(test::representative_spec(), 6, 64, 21, 8);
  Trainer trainer(net, TrainerOptions{});
  EXPECT_THROW((void)trainer.evaluate(both), std::invalid_argument);  // x and fill: one of them
}

TEST(Reproducibility, TheShuffleSeedAndTheShardCountMatter) {
  const std::vector<float> reference = train_noise(2, 1);
  EXPECT_FALSE(same_bits(reference, train_noise(2, 2)));
  EXPECT_FALSE(same_bits(reference, train_noise(2, 1, 2)));  // another summation order: last-bit differences
}

TEST(Trainer, EvaluateIsTheWeightedMeanCrossEntropyAndPredictAllMatchesPredict) {
  Dataset data = random_dataset(37, 6, 64, 21, 6);
  data.weight = random_values<float>(37, 7, 1.0);
  for (float& w : data.weight) w = std::abs(w);
  Network net(test::representative_spec(), 6, 64, 21, 8);
  TrainerOptions options;
  options.batch_size = 8;
  options.class_weights.assign(21, 1.0f);
  options.class_weights[3] = 4.0f;
  Trainer trainer(net, options);

  const std::vector<float> logits = net.forward(data.x.data(), 37);
  const double expected = weighted_cross_entropy(logits.data(), 37, 21, data.y.data(), data.weight.data(),
                                                 options.class_weights.data(), static_cast<float*>(nullptr));
  const Evaluation e = trainer.evaluate(data);
  EXPECT_NEAR(e.loss, expected, 1e-5 * expected);
  EXPECT_EQ(e.samples, 37u);

  const std::vector<float> all = trainer.predict_all(data);
  ASSERT_EQ(all.size(), 37u * 21);
  std::vector<float> one(21);
  int right = 0;
  for (int i = 0; i < 37; ++i) {
    net.predict(data.sample(std::size_t(i)), one.data());
    EXPECT_EQ(std::memcmp(one.data(), all.data() + i * 21, 21 * sizeof(float)), 0) << i;
    right += std::max_element(one.begin(), one.end()) - one.begin() == data.y[std::size_t(i)];
  }
  EXPECT_DOUBLE_EQ(e.accuracy, right / 37.0);
}

TEST(Trainer, TheCallbackStopsTrainingAndEpochsCountOn) {
  const Dataset data = random_dataset(20, 6, 32, 21, 9);
  Network net(test::representative_spec(), 6, 32, 21, 1);
  TrainerOptions options;
  options.epochs = 10;
  Trainer trainer(net, options);
  const auto first = trainer.fit(data, [](const EpochReport& r) { return r.epoch < 2; });
  ASSERT_EQ(first.size(), 2u);
  EXPECT_GT(first[0].loss, 0.0);
  EXPECT_GE(first[0].seconds, 0.0);
  const auto second = trainer.fit(data, [](const EpochReport&) { return false; });
  ASSERT_EQ(second.size(), 1u);
  EXPECT_EQ(second[0].epoch, 3);
  EXPECT_EQ(trainer.optimizer().steps(), 3);  // one batch of 20 per epoch
}

// on_batch reports every batch of every epoch; its last report of an epoch is
// that epoch's report; and it only observes: the parameters are the same bits
// with it and without it.
TEST(Trainer, TheBatchCallbackReportsEveryBatchAndChangesNothing) {
  Dataset data = random_dataset(100, 6, 64, 21, 3);  // batch 16: 7 batches, the last of 4
  const auto train = [&](bool observe, std::vector<BatchReport>* seen, std::vector<EpochReport>* epochs) {
    Network net(test::representative_spec(), 6, 64, 21, 8);
    TrainerOptions options;
    options.batch_size = 16;
    options.epochs = 2;
    options.optimizer = OptimizerOptions::adam(1e-3f);
    if (observe) options.on_batch = [seen](const BatchReport& b) { seen->push_back(b); };
    Trainer trainer(net, options);
    *epochs = trainer.fit(data);
    return net.flat_parameters();
  };
  std::vector<BatchReport> seen;
  std::vector<EpochReport> epochs, unobserved_epochs;
  const std::vector<float> observed = train(true, &seen, &epochs);
  EXPECT_TRUE(same_bits(observed, train(false, nullptr, &unobserved_epochs)));
  ASSERT_EQ(epochs.size(), 2u);
  ASSERT_EQ(seen.size(), 14u);
  for (std::size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(seen[i].epoch, static_cast<int>(i / 7) + 1) << i;
    EXPECT_EQ(seen[i].batch, static_cast<int>(i % 7) + 1) << i;
    EXPECT_EQ(seen[i].batches, 7) << i;
    EXPECT_GE(seen[i].seconds, 0.0) << i;
  }
  for (int e = 0; e < 2; ++e) {
    const BatchReport& last = seen[static_cast<std::size_t>(e) * 7 + 6];
    EXPECT_DOUBLE_EQ(last.loss, epochs[static_cast<std::size_t>(e)].loss) << e;
    EXPECT_DOUBLE_EQ(last.accuracy, epochs[static_cast<std::size_t>(e)].accuracy) << e;
    EXPECT_LE(last.seconds, epochs[static_cast<std::size_t>(e)].seconds) << e;
  }
}

TEST(Trainer, RejectsDataThatDoesNotFitTheNetwork) {
  Network net(test::representative_spec(), 6, 32, 21, 1);
  Trainer trainer(net, TrainerOptions{});
  EXPECT_THROW(trainer.fit(random_dataset(4, 6, 64, 21, 1)), std::invalid_argument);  // window 64, not 32
  Dataset bad_label = random_dataset(4, 6, 32, 21, 1);
  bad_label.y[2] = 21;
  EXPECT_THROW((void)trainer.evaluate(bad_label), std::invalid_argument);
  TrainerOptions wrong_weights;
  wrong_weights.class_weights.assign(6, 1.0f);
  EXPECT_THROW(Trainer(net, wrong_weights), std::invalid_argument);
}

}  // namespace
// A stop request raised by the first epoch's callback ends fit() within the
// next epoch's first batch: no second report, and the parameters are those
// after one epoch (the cut epoch trained no batch).
TEST(Trainer, AStopRequestEndsFitWithinOneBatch) {
  Dataset data = random_dataset(64, 6, 64, 21, 3);
  Network net(test::representative_spec(), 6, 64, 21, 8);
  std::atomic<bool> stop{false};
  TrainerOptions options;
  options.batch_size = 8;
  options.epochs = 5;
  options.stop = &stop;
  Trainer trainer(net, options);
  std::vector<float> after_first;
  const auto reports = trainer.fit(data, [&](const EpochReport&) {
    after_first = net.flat_parameters();
    stop = true;
    return true;  // the callback would go on; the flag alone stops it
  });
  EXPECT_EQ(reports.size(), 1u);
  EXPECT_EQ(net.flat_parameters(), after_first);
  // Set before fit(): no batch at all.
  const std::vector<float> before = net.flat_parameters();
  EXPECT_TRUE(trainer.fit(data).empty());
  EXPECT_EQ(net.flat_parameters(), before);
}

}  // namespace rotorguard::cnn
