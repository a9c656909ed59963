// rotorguard-eval's classification of a recording's evaluated windows with
// a model: on every core of the worker pool, one flight at a time (a
// flight's windows only ever exist one at a time). A network that streams
// exactly runs sample by sample as rotorguard-inference runs it (within 1e-5
// of the full window, cnn/streaming.hpp); any other, or with full_windows,
// one full window per evaluated sample.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "cnn/network.hpp"
#include "dataset/dataset.hpp"
#include "evaluate/metrics.hpp"
#include "evaluate/rotors.hpp"
#include "model/model_file.hpp"

namespace rotorguard::cnn {
class WorkerPool;
}

namespace rotorguard::evaluate {

struct Classified {
  std::vector<WindowPrediction> preds;  // the windows of the kTest flights, by flight and stamp
  std::vector<RotorWindow> rotors;      // the same windows' rotors (truth; the heads' estimate with rotor heads)
  bool rotors_estimated = false;        // the model has per-rotor heads
  bool streamed = false;
  int threads = 1;
  double seconds = 0;
  std::string how() const;  // "classified in 5.9 s (65235 windows/s on 2 threads, streaming: ...)"
};

// Throws std::runtime_error naming `data` when no window is evaluated.
Classified classify(const model::ModelFile& m, const std::vector<std::unique_ptr<cnn::Network>>& nets,
                    const dataset::Recording& rec, const dataset::WindowSpec& spec, const EvalOptions& options,
                    bool full_windows, const std::string& data, cnn::WorkerPool& pool);

}  // namespace rotorguard::evaluate
