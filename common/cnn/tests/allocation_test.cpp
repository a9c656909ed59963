// predict() and the training loop allocate nothing once set up. The test binary
// interposes the C allocator (every operator new and every Eigen buffer ends in
// it) and counts calls while a flag is up. Not under ASan/TSan, which own malloc.
#include <gtest/gtest.h>

#include <cstdlib>
#include <vector>

#include "cnn/network.hpp"
#include "cnn/streaming.hpp"
#include "cnn/trainer.hpp"
#include "test_support.hpp"

#include "allocation_counter.hpp"

namespace rotorguard::cnn {
namespace {

using rotorguard::testing::allocations_in;

TEST(Allocation, TheCounterSeesAllocations) {
  if (!ROTORGUARD_COUNT_ALLOCATIONS) GTEST_SKIP() << "sanitizer build";
  EXPECT_GE(allocations_in([] {
              std::vector<float> v(1000);         // operator new
              float* volatile escape = v.data();  // volatile: the compiler may not elide the pair
              void* volatile raw = std::malloc(16);
              std::free(raw);
              (void)escape;
            }),
            2);
}

TEST(Allocation, PredictAllocatesNothing) {
  if (!ROTORGUARD_COUNT_ALLOCATIONS) GTEST_SKIP() << "sanitizer build";
  for (int window : {128, 256}) {  // 256: im2col GEMMs past Eigen's 128 KiB stack panels without tiling
    Network net(test::representative_spec(), 6, window, 21, 1);
    const std::vector<float> x = test::random_values<float>(6 * std::size_t(window), 2);
    std::vector<float> p(21);
    EXPECT_EQ(allocations_in([&] {
                for (int i = 0; i < 10; ++i) net.predict(x.data(), p.data());
              }),
              0)
        << "window " << window;
  }
}

TEST(Allocation, StreamingPushAllocatesNothing) {
  if (!ROTORGUARD_COUNT_ALLOCATIONS) GTEST_SKIP() << "sanitizer build";
  const NetworkSpec spec = {LayerSpec::conv1d(16, 5, 1), LayerSpec::relu(),       LayerSpec::conv1d(16, 3, 4),
                            LayerSpec::relu(),           LayerSpec::avg_pool1d(4), LayerSpec::conv1d(32, 3, 8),
                            LayerSpec::relu(),           LayerSpec::last_step(),   LayerSpec::dense(32),
                            LayerSpec::relu(),           LayerSpec::dense()};
  Network net(spec, 6, 256, 21, 1);
  const StreamingNetwork stream(net);
  StreamingNetwork::State a = stream.make_state(), b = stream.make_state();
  const std::vector<float> x = test::random_values<float>(6 * 1000, 2);
  std::vector<float> p(21);
  int ready = 0;
  EXPECT_EQ(allocations_in([&] {
              for (int t = 0; t < 1000; ++t) {
                ready += stream.push(a, x.data() + 6 * t, p.data());
                ready += stream.push(b, x.data() + 6 * (999 - t), p.data());
                if (t == 500) stream.reset(b);
              }
            }),
            0);
  EXPECT_GT(ready, 1000);
}

TEST(Allocation, TrainingAllocatesNothingPerBatchOrEpoch) {
  if (!ROTORGUARD_COUNT_ALLOCATIONS) GTEST_SKIP() << "sanitizer build";
  const Dataset data = test::random_dataset(64, 6, 64, 21, 3);
  Network net(test::representative_spec(), 6, 64, 21, 1);
  TrainerOptions options;
  options.batch_size = 16;
  options.threads = 2;
  const auto per_fit = [&](int epochs) {
    options.epochs = epochs;
    Trainer trainer(net, options);
    return allocations_in([&] { trainer.fit(data); });
  };
  const long one = per_fit(1);
  EXPECT_EQ(per_fit(4), one);  // 4 x the batches, the same allocations: only fit()'s own set-up
  EXPECT_LE(one, 4);
}

}  // namespace
}  // namespace rotorguard::cnn
