// StreamingNetwork against BasicNetwork::predict on the window that ends at
// each sample, and the networks it refuses.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "cnn/network.hpp"
#include "cnn/streaming.hpp"
#include "test_support.hpp"

namespace rotorguard::cnn {
namespace {

// Every layer kind that streams: dilated causal convs with fused and separate
// activations, both pools (one strided, one sliding), multiply, last_step and
// two dense layers.
NetworkSpec every_streaming_layer() {
  return {LayerSpec::conv1d(6, 3, 1),   LayerSpec::relu(),          LayerSpec::conv1d(8, 3, 2),
          LayerSpec::tanh(),            LayerSpec::avg_pool1d(4),    LayerSpec::conv1d(8, 2, 2),
          LayerSpec::relu(),            LayerSpec::max_pool1d(3, 1), LayerSpec::conv1d(10, 3, 3),
          LayerSpec::multiply(),        LayerSpec::relu(),           LayerSpec::avg_pool1d(2, 1),
          LayerSpec::last_step(),       LayerSpec::dense(12),        LayerSpec::relu(),
          LayerSpec::dense()};
}

constexpr int kChannels = 5, kClasses = 7;

// The window of `w` samples ending at sample t of a stream stored [t][c], as [c][t].
std::vector<float> window_at(const std::vector<float>& stream, int t, int w) {
  std::vector<float> x(std::size_t(kChannels) * w);
  for (int c = 0; c < kChannels; ++c)
    for (int i = 0; i < w; ++i) x[std::size_t(c) * w + i] = stream[std::size_t(t - w + 1 + i) * kChannels + c];
  return x;
}

// Streams `samples` random columns and compares each ready output with predict().
void expect_streaming_equals_window(const NetworkSpec& spec, int window, int samples) {
  Network net(spec, kChannels, window, kClasses, 11);
  const StreamingNetwork stream(net);
  ASSERT_LE(stream.receptive_field(), window);
  const std::vector<float> x = test::random_values<float>(std::size_t(samples) * kChannels, 3, 2.0);
  StreamingNetwork::State state = stream.make_state();
  std::vector<float> live(kClasses, -1.0f), full(kClasses);
  int compared = 0;
  double worst = 0;
  for (int t = 0; t < samples; ++t) {
    const bool ready = stream.push(state, x.data() + std::size_t(t) * kChannels, live.data());
    EXPECT_EQ(ready, t + 1 >= stream.receptive_field()) << "sample " << t;
    if (t + 1 < window) continue;
    const std::vector<float> w = window_at(x, t, window);
    net.predict(w.data(), full.data());
    for (int k = 0; k < kClasses; ++k) worst = std::max(worst, double(std::abs(live[k] - full[k])));
    ++compared;
  }
  EXPECT_EQ(compared, samples - window + 1);
  EXPECT_LT(worst, 1e-5) << "window " << window;
}

TEST(Streaming, EqualsTheFullWindowAtEverySample) {
  Network probe(every_streaming_layer(), kChannels, 400, kClasses, 11);
  const int rf = StreamingNetwork(probe).receptive_field();
  // 1 + conv 2 + conv 4 + pool 3, then at period 4: conv 1x2x4 + pool 2x4 + conv 2x3x4 + pool 1x4.
  EXPECT_EQ(rf, 54);
  // The smallest window that holds it and that the first pool aligns to (length
  // - size a multiple of 4), and one far longer: the output depends only on the
  // last 54 samples.
  expect_streaming_equals_window(every_streaming_layer(), 56, 400);
  expect_streaming_equals_window(every_streaming_layer(), 200, 400);
}

TEST(Streaming, ResetStartsTheWarmUpAgainAndForgetsTheHistory) {
  Network net(every_streaming_layer(), kChannels, 56, kClasses, 11);
  const StreamingNetwork stream(net);
  const std::vector<float> a = test::random_values<float>(100 * kChannels, 4), b = test::random_values<float>(
                                                                                 100 * kChannels, 5);
  StreamingNetwork::State s = stream.make_state(), fresh = stream.make_state();
  std::vector<float> p(kClasses), q(kClasses);
  for (int t = 0; t < 100; ++t) stream.push(s, a.data() + t * kChannels, p.data());
  stream.reset(s);
  EXPECT_EQ(s.samples(), 0);
  for (int t = 0; t < 100; ++t) {
    const bool r1 = stream.push(s, b.data() + t * kChannels, p.data());
    const bool r2 = stream.push(fresh, b.data() + t * kChannels, q.data());
    ASSERT_EQ(r1, r2);
    ASSERT_EQ(r1, t + 1 >= stream.receptive_field());
    if (r1) {
      ASSERT_EQ(p, q) << "sample " << t;
    }
  }
}

// Many streams side by side, as rotorguard-inference keeps a fleet: states in
// the caller's storage give what states of their own give, bit for bit, and
// prefetching the next stream's columns before each push changes nothing.
TEST(Streaming, StatesInTheCallersStorageAndPrefetchingChangeNothing) {
  Network net(every_streaming_layer(), kChannels, 56, kClasses, 11);
  const StreamingNetwork stream(net);
  constexpr int kStreams = 3, kSamples = 150;
  const std::size_t stride = (stream.ring_floats() + 15) / 16 * 16;
  AlignedVector<float> storage(stride * kStreams, 123.0f);  // make_state(storage) clears it
  std::vector<StreamingNetwork::State> own, outside;
  for (int i = 0; i < kStreams; ++i) {
    own.push_back(stream.make_state());
    outside.push_back(stream.make_state(storage.data() + std::size_t(i) * stride));
  }
  const std::vector<float> x = test::random_values<float>(std::size_t(kStreams) * kSamples * kChannels, 8);
  std::vector<float> p(kClasses), q(kClasses);
  int compared = 0;
  for (int t = 0; t < kSamples; ++t) {
    for (int i = 0; i < kStreams; ++i) {
      const float* col = x.data() + (std::size_t(t) * kStreams + std::size_t(i)) * kChannels;
      stream.prefetch(outside[std::size_t((i + 1) % kStreams)]);
      const bool r1 = stream.push(own[std::size_t(i)], col, p.data());
      const bool r2 = stream.push(outside[std::size_t(i)], col, q.data());
      ASSERT_EQ(r1, r2);
      if (r1) {
        ASSERT_EQ(p, q) << "stream " << i << " sample " << t;
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, kStreams * (kSamples - stream.receptive_field() + 1));
  // A moved state keeps its rings.
  StreamingNetwork::State moved = std::move(own[0]);
  EXPECT_TRUE(stream.push(moved, x.data(), p.data()));
  EXPECT_TRUE(stream.push(outside[0], x.data(), q.data()));
  EXPECT_EQ(p, q);
}

TEST(Streaming, CountsItsCost) {
  Network net(every_streaming_layer(), kChannels, 56, kClasses, 11);
  const StreamingNetwork stream(net);
  // conv 6x3x5 + 8x3x6 + 8x2x8 + 10x3x8, dense 12x5 + 7x12: one column each.
  EXPECT_EQ(stream.multiply_adds_per_sample(), 90 + 144 + 128 + 240 + 60 + 84);
  EXPECT_LT(stream.multiply_adds_per_sample(), net.flops_per_sample() / 10);
}

void expect_refused(const NetworkSpec& spec, int window, const std::string& message) {
  Network net(spec, kChannels, window, kClasses, 1);
  try {
    StreamingNetwork s(net);
    ADD_FAILURE() << "accepted; expected: " << message;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
  }
}

TEST(Streaming, RefusesWhatCannotStreamExactlyAndSaysWhy) {
  expect_refused({LayerSpec::conv1d(4, 3), LayerSpec::global_avg_pool(), LayerSpec::dense()}, 32,
                 "layer 1 global_avg_pool: cannot stream exactly: the mean over the window depends on where");
  expect_refused({LayerSpec::conv1d(4, 3), LayerSpec::flatten(), LayerSpec::dense()}, 32, "layer 1 flatten");
  expect_refused({LayerSpec::conv1d(4, 3, 1, false), LayerSpec::last_step(), LayerSpec::dense()}, 32,
                 "layer 0 conv1d(4,k3,d1,centred): cannot stream exactly: a centred conv1d reads samples ahead");
  expect_refused({LayerSpec::conv1d(4, 3), LayerSpec::dense()}, 32,
                 "layer 1 dense(classes): cannot stream exactly: a dense layer on a time axis");
  expect_refused({LayerSpec::avg_pool1d(4), LayerSpec::last_step(), LayerSpec::dense()}, 30,
                 "(length 30 - size 4) is not a multiple of stride 4");
  expect_refused({LayerSpec::conv1d(4, 3, 8), LayerSpec::conv1d(4, 3, 16), LayerSpec::last_step(), LayerSpec::dense()},
                 32, "the receptive field (49 samples) is longer than the window (32)");
}


// An ensemble streams as the softmax of its members' mean logits, each member
// computed on the full window; it is ready once its widest member is.
TEST(Streaming, AnEnsembleIsTheSoftmaxOfItsMembersMeanLogits) {
  const int window = 64;
  Network a(every_streaming_layer(), kChannels, window, kClasses, 11);
  Network b({LayerSpec::conv1d(4, 5, 1), LayerSpec::relu(), LayerSpec::last_step(), LayerSpec::dense()}, kChannels,
            window, kClasses, 12);
  const StreamingNetwork stream({&a, &b});
  EXPECT_EQ(stream.members(), 2);
  EXPECT_EQ(stream.receptive_field(), std::max(StreamingNetwork(a).receptive_field(), StreamingNetwork(b).receptive_field()));
  EXPECT_EQ(stream.multiply_adds_per_sample(),
            StreamingNetwork(a).multiply_adds_per_sample() + StreamingNetwork(b).multiply_adds_per_sample());
  const int samples = 300;
  const std::vector<float> x = test::random_values<float>(std::size_t(samples) * kChannels, 4, 2.0);
  StreamingNetwork::State state = stream.make_state();
  std::vector<float> live(kClasses), za(kClasses), zb(kClasses), want(kClasses), alone(kClasses);
  double worst = 0, apart = 0;
  for (int t = 0; t < samples; ++t) {
    const bool ready = stream.push(state, x.data() + std::size_t(t) * kChannels, live.data());
    EXPECT_EQ(ready, t + 1 >= stream.receptive_field());
    if (t + 1 < window) continue;
    const std::vector<float> w = window_at(x, t, window);
    a.predict_logits(w.data(), za.data());
    b.predict_logits(w.data(), zb.data());
    float top = -1e30f, sum = 0;
    for (int k = 0; k < kClasses; ++k) top = std::max(top, want[k] = 0.5f * (za[k] + zb[k]));
    for (int k = 0; k < kClasses; ++k) sum += want[k] = std::exp(want[k] - top);
    a.predict(w.data(), alone.data());
    for (int k = 0; k < kClasses; ++k) {
      worst = std::max(worst, double(std::abs(live[k] - want[k] / sum)));
      apart = std::max(apart, double(std::abs(live[k] - alone[k])));
    }
  }
  EXPECT_LT(worst, 1e-5);
  EXPECT_GT(apart, 1e-3);  // not simply the first member
}

TEST(Streaming, RefusesAnEnsembleOfMembersOnAnotherInput) {
  Network a(every_streaming_layer(), kChannels, 64, kClasses, 11);
  Network b({LayerSpec::conv1d(4, 5, 1), LayerSpec::last_step(), LayerSpec::dense()}, kChannels, 64, kClasses + 1, 12);
  try {
    StreamingNetwork s({&a, &b});
    ADD_FAILURE() << "accepted members with different classes";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ensemble member 2"), std::string::npos) << e.what();
  }
}
}  // namespace
}  // namespace rotorguard::cnn
