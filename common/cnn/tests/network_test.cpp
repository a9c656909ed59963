#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <set>
#include <stdexcept>
#include <vector>

#include "cnn/loss.hpp"
#include "cnn/network.hpp"
#include "test_support.hpp"

namespace rotorguard::cnn {
namespace {

using test::random_values;
using test::representative_spec;

bool same_bits(const float* a, const float* b, std::size_t n) { return std::memcmp(a, b, n * sizeof(float)) == 0; }

// Three causal convolutions (dilations 1, 2, 4): receptive field 1 + 4 + 4 + 8 = 17 samples.
// Tanh between them, not ReLU, so that a change at t0 always reaches the next layer's t0.
NetworkSpec causal_stack() {
  return {LayerSpec::conv1d(4, 5, 1), LayerSpec::tanh(), LayerSpec::conv1d(4, 3, 2), LayerSpec::tanh(),
          LayerSpec::conv1d(4, 3, 4), LayerSpec::last_step(), LayerSpec::dense()};
}

TEST(Causality, ChangingTheInputAtTDoesNotChangeConvOutputsBeforeT) {
  const int channels = 3, window = 40;
  const Network net(causal_stack(), channels, window, 5, 3);
  Workspace ws = net.make_workspace(2);
  for (int t0 : {0, 1, 17, 39}) {
    const std::vector<float> x = random_values<float>(std::size_t(channels) * window, 100 + t0);
    std::copy(x.begin(), x.end(), ws.input(0));
    std::copy(x.begin(), x.end(), ws.input(1));
    for (int c = 0; c < channels; ++c)
      for (int t = t0; t < window; ++t) ws.input(1)[c * window + t] += 0.5f;  // a step at t0 on every channel
    net.forward(ws, 2);
    for (int layer : {0, 2, 4}) {  // the three Conv1D outputs
      bool changed_at_t0 = false;
      for (int f = 0; f < 4; ++f) {
        const float* before = ws.output(layer, 0) + f * window;
        const float* after = ws.output(layer, 1) + f * window;
        EXPECT_TRUE(same_bits(before, after, std::size_t(t0))) << "layer " << layer << ", filter " << f << ", t0 " << t0;
        changed_at_t0 |= before[t0] != after[t0];
      }
      EXPECT_TRUE(changed_at_t0) << "layer " << layer << " ignores its present, t0 " << t0;
    }
  }
}

TEST(Causality, ACentredConvSeesAhead) {
  const int window = 20, t0 = 10;
  const Network net({LayerSpec::conv1d(2, 3, 2, false), LayerSpec::flatten(), LayerSpec::dense()}, 1, window, 2, 3);
  Workspace ws = net.make_workspace(2);
  const std::vector<float> x = random_values<float>(window, 5);
  std::copy(x.begin(), x.end(), ws.input(0));
  std::copy(x.begin(), x.end(), ws.input(1));
  ws.input(1)[t0] += 1.0f;
  net.forward(ws, 2);
  EXPECT_NE(ws.output(0, 0)[t0 - 2], ws.output(0, 1)[t0 - 2]);  // tap 2 of a kernel 3, dilation 2 reads t + 2
  EXPECT_EQ(ws.output(0, 0)[t0 - 3], ws.output(0, 1)[t0 - 3]);
}

TEST(Conv1D, TapKernelMinusOneIsTheCurrentSample) {
  // One channel, one filter, kernel 2, dilation 3: y[t] = w0 x[t-3] + w1 x[t] + b.
  Network net({LayerSpec::conv1d(1, 2, 3), LayerSpec::flatten(), LayerSpec::dense(1)}, 1, 12, 1, 1);
  std::vector<float> params = net.flat_parameters();
  ASSERT_EQ(net.parameters()[0].shape, (std::vector<int>{1, 1, 2}));
  params[0] = 2.0f;   // w0, three samples back
  params[1] = 10.0f;  // w1, now
  params[2] = 0.5f;   // bias
  net.set_flat_parameters(params);
  Workspace ws = net.make_workspace(1);
  std::fill(ws.input(0), ws.input(0) + 12, 0.0f);
  ws.input(0)[5] = 1.0f;  // an impulse at t = 5
  net.forward(ws, 1);
  for (int t = 0; t < 12; ++t) EXPECT_EQ(ws.output(0, 0)[t], t == 5 ? 10.5f : t == 8 ? 2.5f : 0.5f) << t;
}

TEST(Predict, EqualsForwardOnABatchOfOne) {
  Network net(representative_spec(), 6, 128, 21, 9);
  const std::vector<float> x = random_values<float>(6 * 128, 10);
  const std::vector<float> logits = net.forward(x.data(), 1);
  std::vector<float> expected(21), got(21);
  softmax(logits.data(), 21, expected.data());
  net.predict(x.data(), got.data());
  EXPECT_TRUE(same_bits(expected.data(), got.data(), 21));
  float sum = 0;
  for (float p : got) sum += p;
  EXPECT_NEAR(sum, 1.0f, 1e-6);
}

TEST(Predict, EverySampleOfABatchEqualsItsWindowAlone) {
  Network net(representative_spec(), 6, 100, 21, 9);  // 6 x 100: per-sample strides that need padding
  const int n = 5;
  const std::vector<float> x = random_values<float>(std::size_t(n) * 6 * 100, 11);
  const std::vector<float> logits = net.forward(x.data(), n);
  Network copy = net;  // another instance: its own buffers, shared layers
  for (int i = 0; i < n; ++i) {
    std::vector<float> expected(21), got(21);
    softmax(logits.data() + i * 21, 21, expected.data());
    copy.predict(x.data() + i * 6 * 100, got.data());
    EXPECT_TRUE(same_bits(expected.data(), got.data(), 21)) << "sample " << i;
  }
}

TEST(Parameters, FlatSaveAndRestoreRoundTripsExactly) {
  Network a(representative_spec(), 6, 128, 21, 1);
  Network b(representative_spec(), 6, 128, 21, 2);
  const std::vector<float> saved = a.flat_parameters();
  ASSERT_FALSE(same_bits(saved.data(), b.parameter_data(), saved.size()));
  b.set_flat_parameters(saved);
  EXPECT_TRUE(same_bits(saved.data(), b.flat_parameters().data(), saved.size()));
  const std::vector<float> x = random_values<float>(6 * 128, 3);
  std::vector<float> pa(21), pb(21);
  a.predict(x.data(), pa.data());
  b.predict(x.data(), pb.data());
  EXPECT_TRUE(same_bits(pa.data(), pb.data(), 21));
  EXPECT_THROW(b.set_flat_parameters(std::vector<float>(saved.size() - 1)), std::invalid_argument);
}

TEST(Parameters, InfoDescribesEveryTensorContiguously) {
  const Network net(representative_spec(), 6, 128, 21, 1);
  std::size_t next = 0;
  std::set<std::string> names;
  for (const ParamInfo& p : net.parameters()) {
    std::size_t product = 1;
    for (int d : p.shape) product *= std::size_t(d);
    EXPECT_EQ(p.size, product) << p.name;
    EXPECT_EQ(p.offset, next) << p.name;
    next += p.size;
    names.insert(p.name);
  }
  EXPECT_EQ(next, net.parameter_count());
  EXPECT_EQ(names.size(), net.parameters().size());
  EXPECT_EQ(net.parameters().front().name, "0.conv1d.weight");
  EXPECT_EQ(net.parameters().front().shape, (std::vector<int>{16, 6, 5}));
  EXPECT_EQ(net.parameters().back().name, "7.dense.bias");
  EXPECT_EQ(net.parameters().back().shape, (std::vector<int>{21}));
}

TEST(Parameters, SameSeedSameWeightsHeBeforeReLUGlorotElsewhere) {
  const Network a(representative_spec(), 6, 128, 21, 5), b(representative_spec(), 6, 128, 21, 5);
  EXPECT_TRUE(same_bits(a.parameter_data(), b.parameter_data(), a.parameter_count()));
  // Uniform in [-limit, limit): the largest |w| is close to the limit, the variance limit^2 / 3.
  const auto check = [&](const ParamInfo& p, double limit) {
    double largest = 0, square = 0;
    for (std::size_t i = 0; i < p.size; ++i) {
      const double w = a.parameter_data()[p.offset + i];
      largest = std::max(largest, std::abs(w));
      square += w * w;
    }
    EXPECT_LE(largest, limit) << p.name;
    EXPECT_GT(largest, 0.9 * limit) << p.name;
    EXPECT_NEAR(square / double(p.size), limit * limit / 3, 0.15 * limit * limit / 3) << p.name;
  };
  check(a.parameters()[2], std::sqrt(6.0 / (16 * 5)));         // conv 2, before a ReLU: He, fan_in 16 x 5
  check(a.parameters()[6], std::sqrt(6.0 / (32 + 21)));         // dense: Glorot, fan_in 32, fan_out 21
  for (std::size_t i = 0; i < 21; ++i) EXPECT_EQ(a.parameter_data()[a.parameters()[7].offset + i], 0.0f);
}

TEST(Describe, ListsLayersShapesParametersAndCost) {
  const Network net(representative_spec(), 6, 128, 21, 1);
  // 16*6*5+16 + 32*16*5+32 + 32*32*5+32 + 21*32+21
  EXPECT_EQ(net.parameter_count(), 8933u);
  // 128 * (16*6*5 + 32*16*5 + 32*32*5) + 21*32
  EXPECT_EQ(net.flops_per_sample(), 1045152);
  const std::string text = net.describe();
  for (const char* part : {"conv1d(16,k5,d1)", "conv1d(32,k5,d4)", "32 x 128", "global_avg_pool", "dense(classes)",
                           "8933 parameters", "1045152 multiply-adds"})
    EXPECT_NE(text.find(part), std::string::npos) << part << " not in\n" << text;
  EXPECT_EQ(net.output_shape(6).channels, 32);
  EXPECT_EQ(net.output_shape(6).length, 1);
}

TEST(Construction, RejectsSpecsThatDoNotFit) {
  using L = LayerSpec;
  EXPECT_THROW(Network({L::dense(5)}, 6, 64, 21, 1), std::invalid_argument);              // 5 logits for 21 classes
  EXPECT_THROW(Network({L::max_pool1d(80), L::dense()}, 6, 64, 21, 1), std::invalid_argument);  // window 80 > 64
  EXPECT_THROW(Network({L::conv1d(0, 3), L::dense()}, 6, 64, 21, 1), std::invalid_argument);
  EXPECT_THROW(Network({}, 6, 64, 21, 1), std::invalid_argument);
  EXPECT_THROW(Network({L::dense()}, 0, 64, 21, 1), std::invalid_argument);
  EXPECT_NO_THROW(Network({L::avg_pool1d(4, 2), L::flatten(), L::dense()}, 6, 64, 21, 1));
}

}  // namespace
}  // namespace rotorguard::cnn
