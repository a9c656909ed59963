// Throughput of the CNN on the representative network: a 6 x 128 window,
// Conv(16,k5,d1)-ReLU-Conv(32,k5,d2)-ReLU-Conv(32,k5,d4)-ReLU-GlobalAvgPool-Dense(21).
// Training (batch 32, Adam) and batched inference with 1 and 2 threads, and
// predict() one window at a time, in samples per second.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "cnn/network.hpp"
#include "cnn/random.hpp"
#include "cnn/trainer.hpp"
#include "config/print_schema.hpp"

namespace cnn = rotorguard::cnn;

namespace {

cnn::NetworkSpec representative_spec() {
  using L = cnn::LayerSpec;
  return {L::conv1d(16, 5, 1), L::relu(), L::conv1d(32, 5, 2), L::relu(), L::conv1d(32, 5, 4), L::relu(),
          L::global_avg_pool(), L::dense()};
}

cnn::Dataset noise(std::size_t n, int channels, int window, int classes) {
  cnn::Dataset d;
  d.channels = channels;
  d.window = window;
  d.classes = classes;
  std::mt19937_64 rng(1);
  d.x.resize(n * std::size_t(channels) * window);
  for (float& v : d.x) v = static_cast<float>(2 * cnn::uniform01(rng) - 1);
  for (std::size_t i = 0; i < n; ++i) d.y.push_back(static_cast<int>(cnn::uniform_index(rng, std::uint64_t(classes))));
  return d;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The best of `trials` runs of fn() (seconds each): other work on the machine only slows a run down.
template <typename Fn>
double best_seconds(int trials, Fn&& fn) {
  double best = 1e30;
  for (int i = 0; i < trials; ++i) {
    const auto start = std::chrono::steady_clock::now();
    fn();
    best = std::min(best, seconds_since(start));
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  if (rotorguard::config::print_schema_requested(argc, argv, "rotorguard-bench-cnn", {})) return 0;
  const std::size_t n = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 2048;
  const int trials = argc > 2 ? std::atoi(argv[2]) : 3;
  const int channels = 6, window = 128, classes = 21;
  const cnn::Dataset data = noise(n, channels, window, classes);
  cnn::Network net(representative_spec(), channels, window, classes, 1);
  std::printf("%s", net.describe().c_str());
  std::printf("%zu windows, best of %d runs\n", n, trials);
  for (int threads : {1, 2}) {
    cnn::TrainerOptions options;
    options.batch_size = 32;
    options.epochs = 1;
    options.threads = threads;
    cnn::Trainer trainer(net, options);
    trainer.fit(data);  // warm-up
    const double train = best_seconds(trials, [&] { trainer.fit(data); });
    const double infer = best_seconds(trials, [&] { (void)trainer.predict_all(data); });
    std::printf("threads %d: train %8.0f samples/s (batch 32, Adam), batched inference %8.0f samples/s\n", threads,
                double(n) / train, double(n) / infer);
  }
  std::vector<float> p(classes);
  const double seconds = best_seconds(trials, [&] {
    for (std::size_t i = 0; i < n; ++i) net.predict(data.sample(i), p.data());
  });
  std::printf("predict(), one window at a time on 1 thread: %8.0f samples/s (%.1f us per window)\n", double(n) / seconds,
              1e6 * seconds / double(n));
  return 0;
}
