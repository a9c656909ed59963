#include "evaluate/classify.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "cnn/loss.hpp"
#include "cnn/streaming.hpp"
#include "cnn/worker_pool.hpp"
#include "labels/labels.hpp"
#include "model/network_json.hpp"

namespace rotorguard::evaluate {

Classified classify(const model::ModelFile& m, const std::vector<std::unique_ptr<cnn::Network>>& nets,
                    const dataset::Recording& rec, const dataset::WindowSpec& spec, const EvalOptions& options,
                    bool full_windows, const std::string& data, cnn::WorkerPool& pool) {
  Classified result;
  const dataset::Normalisation norm{m.mean, m.stddev};
  // Classify on every core, one flight at a time (a flight's windows only ever
  // exist one at a time: the test split of the default campaign at stride 4 is
  // tens of GB of windows). A network that streams exactly runs sample by
  // sample as rotorguard-inference runs it (within 1e-5 of the full window,
  // cnn/streaming.hpp); any other, one full window per evaluated sample.
  const std::vector<dataset::WindowEnd> ends = dataset::window_ends(rec, dataset::Split::kTest, spec);
  if (ends.empty()) throw std::runtime_error(data + ": no windows to evaluate");
  std::vector<std::pair<std::size_t, std::size_t>> ranges;  // [first, last) of each flight's windows in ends
  for (std::size_t i = 0; i < ends.size(); ++i) {
    if (i == 0 || ends[i].flight != ends[i - 1].flight) ranges.emplace_back(i, i);
    ranges.back().second = i + 1;
  }
  std::unique_ptr<cnn::StreamingNetwork> stream;
  if (!spec.rows && !full_windows) {
    try {
      stream = std::make_unique<cnn::StreamingNetwork>(model::pointers(nets), m.rotor_heads);
    } catch (const std::invalid_argument&) {
    }
  }
  std::vector<WindowPrediction>& preds = result.preds;
  std::vector<RotorWindow>& rotor_windows = result.rotors;
  preds.resize(ends.size());
  rotor_windows.resize(ends.size());
  result.rotors_estimated = m.rotor_heads > 0;
  const auto t0 = std::chrono::steady_clock::now();
  {
    std::atomic<std::size_t> next{0};
    const int c = rec.channels;
    pool.run([&](int) {
      std::vector<cnn::Network> local;
      for (const auto& n : nets) local.push_back(*n);
      const int classes = static_cast<int>(m.class_names.size());
      const cnn::Heads heads{classes, m.rotor_heads};
      std::vector<float> z(std::size_t(heads.outputs())), zm(z.size()), out(z.size());
      cnn::StreamingNetwork::State state = stream ? stream->make_state() : cnn::StreamingNetwork::State{};
      std::vector<float> x(static_cast<std::size_t>(c) * (spec.rows ? 1 : spec.window));
      // The window's outputs to its prediction: the classes' probabilities,
      // and each rotor's state (the heads', or the label's without them).
      const auto take = [&](std::size_t i, const float* o) {
        std::copy(o, o + classes, preds[i].probabilities.begin());
        evaluate::RotorWindow& rw = rotor_windows[i];
        for (int r = 0; r < 4; ++r) {
          if (heads.rotors > 0) {
            rw.condition[std::size_t(r)] = static_cast<std::uint8_t>(cnn::rotor_condition_of(o, heads, r, options.condition_weight.data()));
            rw.effectiveness[std::size_t(r)] = o[heads.effectiveness(r)];
          } else {
            rw.effectiveness[std::size_t(r)] = std::numeric_limits<float>::quiet_NaN();
          }
        }
      };
      for (std::size_t r = next++; r < ranges.size(); r = next++) {
        const auto [first, last] = ranges[r];
        const dataset::Flight& f = rec.flights[ends[first].flight];
        for (std::size_t i = first; i < last; ++i) {
          const std::size_t s = ends[i].sample;
          preds[i].flight = f.id;
          preds[i].stamp_ns = f.stamp_ns[s];
          preds[i].truth = f.truth[s];
          if (!f.rotors.empty()) {
            for (std::size_t k = 0; k < 4; ++k) {
              rotor_windows[i].truth_condition[k] = f.rotors[s].condition[k];
              rotor_windows[i].truth_effectiveness[k] = f.rotors[s].effectiveness_of(int(k));
            }
          }
        }
        if (stream) {
          stream->reset(state);
          std::size_t i = first;
          for (std::size_t s = 0; s <= ends[last - 1].sample; ++s) {
            for (int k = 0; k < c; ++k) x[k] = (f.samples[s * c + k] - norm.mean[k]) / norm.stddev[k];
            stream->push(state, x.data(), out.data());
            if (s == ends[i].sample) take(i++, out.data());
          }
          continue;
        }
        for (std::size_t i = first; i < last; ++i) {
          const std::size_t s = ends[i].sample;
          if (spec.rows) {
            for (int k = 0; k < c; ++k) {
              const float v = f.samples[s * c + k];
              x[k] = std::isfinite(v) ? (v - norm.mean[k]) / norm.stddev[k] : 0.0f;
            }
          } else {
            dataset::window_at(rec, f, s, spec.window, norm, x.data());
          }
          if (local.size() == 1 && heads.rotors == 0) {
            local.front().predict(x.data(), preds[i].probabilities.data());
            continue;
          }
          // An ensemble: the softmax of the members' mean logits, as it streams.
          std::fill(z.begin(), z.end(), 0.0f);
          for (auto& n : local) {
            n.predict_logits(x.data(), zm.data());
            for (std::size_t k = 0; k < z.size(); ++k) z[k] += zm[k] / static_cast<float>(local.size());
          }
          cnn::activate(z.data(), heads, out.data());
          take(i, out.data());
        }
      }
    });
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.threads = pool.size();
  result.streamed = stream != nullptr;
  return result;
}

std::string Classified::how() const {
  return fmt::format("classified in {:.1f} s ({:.0f} windows/s on {} threads, {})", seconds,
                     static_cast<double>(preds.size()) / std::max(seconds, 1e-9), threads,
                     streamed ? "streaming: one column per sample" : "one full window per evaluated sample");
}

}  // namespace rotorguard::evaluate
