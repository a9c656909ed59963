// The CNN's cost per IMU sample on a model file: StreamingNetwork::push (one
// new column per sample, every causal layer computing only its newest output)
// against Network::predict on the whole window ending at the sample, one
// thread, batch 1. bench/inference_vs_pytorch.sh runs it beside PyTorch.
//
//   rotorguard-bench-stream MODEL.rgm [SAMPLES]   (--help says more)
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <string>
#include <random>
#include <vector>

#include "cnn/streaming.hpp"
#include "model/network_json.hpp"
#include "config/print_schema.hpp"

namespace cnn = rotorguard::cnn;
namespace model = rotorguard::model;

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The best of three runs of fn() (seconds): other work only slows a run down.
template <typename Fn>
double best_of_three(Fn&& fn) {
  double best = 1e30;
  for (int i = 0; i < 3; ++i) {
    const auto start = std::chrono::steady_clock::now();
    fn();
    best = std::min(best, seconds_since(start));
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) try {
  CLI::App app{"rotorguard-bench-stream: the CNN's cost per IMU sample on a model file, streaming (each causal "
               "layer computes only its newest output) against the whole window at every sample; one thread, "
               "batch 1, the best of three runs. Every network of an ensemble runs.",
               "rotorguard-bench-stream"};
  std::string path;
  int samples = 200000;
  app.add_option("model", path, "Model file (.rgm)")->required()->check(CLI::ExistingFile);
  app.add_option("samples", samples, "IMU samples streamed")->check(CLI::Range(1, 100000000))->capture_default_str();
  rotorguard::config::add_print_schema(app, "rotorguard-bench-stream", {});
  CLI11_PARSE(app, argc, argv);
  const model::ModelFile m = model::load(path);
  const auto nets = model::networks_of(m, path);
  const cnn::StreamingNetwork stream(model::pointers(nets), m.rotor_heads);
  cnn::Network& net = *nets.front();  // the full-window figures run every member, the zero window the first
  const int c = net.in_channels(), w = net.window(), k = net.classes();
  // Normalised input: zero mean, unit variance, as the model sees it.
  std::mt19937_64 rng(1);
  std::normal_distribution<float> normal;
  std::vector<float> columns(std::size_t(samples + w) * c);
  for (float& v : columns) v = normal(rng);
  std::vector<float> p(std::size_t(std::max(k, stream.outputs())));
  float sink = 0;

  cnn::StreamingNetwork::State state = stream.make_state();
  const double stream_s = best_of_three([&] {
    stream.reset(state);
    for (int t = 0; t < samples; ++t) {
      stream.push(state, columns.data() + std::size_t(t) * c, p.data());
      sink += p[0];
    }
  });
  // The full window at every sample costs the same at any sample: time fewer.
  const int windows = std::max(1, samples / 50);
  std::vector<float> x(std::size_t(c) * w);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = columns[i];
  const double full_s = best_of_three([&] {
    for (int i = 0; i < windows; ++i) {
      x[std::size_t(i % c) * w] += 1e-3f;  // not the same window twice
      for (const auto& n : nets) {
        n->predict(x.data(), p.data());
        sink += p[0];
      }
    }
  });
  const double stream_us = 1e6 * stream_s / samples, full_us = 1e6 * full_s / windows;
  std::vector<float> zero(std::size_t(c) * w, 0.0f);
  net.predict(zero.data(), p.data());
  const int top = static_cast<int>(std::max_element(p.begin(), p.end()) - p.begin());
  std::printf("model %s: %d channels x %d samples, %d classes, receptive field %d samples\n", path.c_str(), c, w, k,
              stream.receptive_field());
  std::printf("streaming_us_per_sample %.3f   (%lld multiply-adds per sample, %zu floats of state per stream)\n",
              stream_us, static_cast<long long>(stream.multiply_adds_per_sample()), stream.state_floats());
  long long flops = 0;
  for (const auto& n : nets) flops += static_cast<long long>(n->flops_per_sample());
  std::printf("full_window_us_per_sample %.3f   (%lld multiply-adds per window, %d network(s))\n", full_us, flops,
              stream.members());
  std::printf("full_window_over_streaming %.1f\n", full_us / stream_us);
  std::printf("zero_window_top_class %d p %.6f\n", top, p[std::size_t(top)]);
  return sink == 12345.0f ? 3 : 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "rotorguard-bench-stream: %s\n", e.what());
  return 1;
}
