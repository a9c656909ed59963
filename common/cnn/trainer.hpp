// Mini-batch training of a Network on an in-memory data set.
//
// Determinism: each batch is cut into `shards` fixed slices (shard s holds batch
// positions [n*s/shards, n*(s+1)/shards)); each slice's gradient goes into its own
// buffer, thread t works the slices t, t + threads, ..., and the buffers are summed
// in slice order. The parameters after training therefore depend on the seed and
// on `shards`, not on `threads` or timing: threads = 1 and threads = 2 give
// bit-identical networks (on one machine and build).
//
// Loss: the weighted mean softmax cross-entropy of a batch, weight of sample i =
// Dataset::weight[i] (1 when empty) x class_weights[y_i] (1 when empty). With
// per-rotor heads (TrainerOptions::rotor_heads, cnn/heads.hpp) each sample's
// loss adds its rotors' condition and effectiveness terms (head_loss).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "cnn/heads.hpp"
#include "cnn/network.hpp"
#include "cnn/optimizer.hpp"

namespace rotorguard::cnn {

class WorkerPool;

struct Dataset {
  int channels = 0, window = 0, classes = 0;
  std::vector<float> x;       // N x channels x window: sample-major, then channel-major ([n][c][t])
  // Instead of x (left empty): fill(i, out) writes window i (channels x
  // window floats, [c][t]) when a batch needs it. Overlapping windows of a
  // long recording then cost nothing beyond the recording (x of the default
  // campaign's train windows is 11 GB). Called from the trainer's threads at
  // once: it must be safe to (a pure function of i).
  std::function<void(std::size_t, float*)> fill;
  std::vector<int> y;         // N labels in [0, classes)
  std::vector<float> weight;  // per-sample loss weight; empty = all 1
  std::vector<RotorTruth> rotors;  // per-sample rotor truth: N of them with per-rotor heads, else empty

  std::size_t size() const noexcept { return y.size(); }
  // Window i in x (not with fill).
  const float* sample(std::size_t i) const noexcept { return x.data() + i * std::size_t(channels) * window; }
  // Window i into out, from x or fill.
  void window_into(std::size_t i, float* out) const;
};

// Where an epoch is, after each of its batches (for a progress display).
struct BatchReport {
  int epoch = 0;          // 1-based, as EpochReport
  int batch = 0;          // batches done in this epoch, 1..batches
  int batches = 0;        // batches per epoch
  double loss = 0;        // weighted mean loss of the epoch so far
  double accuracy = 0;    // fraction right of the epoch's samples so far
  double seconds = 0;     // wall time of the epoch so far
};

// Called on fit()'s thread after every batch: keep it cheap.
using BatchCallback = std::function<void(const BatchReport&)>;

struct TrainerOptions {
  int batch_size = 32;
  int epochs = 10;
  std::uint64_t seed = 1;            // shuffle: a fresh permutation every epoch
  int threads = 2;                   // including the caller; more than `shards` do not help
  int shards = 4;                    // fixed gradient slices per batch (see above)
  OptimizerOptions optimizer;
  std::vector<float> class_weights;  // loss weight per class; empty = all 1
  // Per-rotor heads (cnn/heads.hpp): 0 none, else kMaxRotorHeads; the network
  // then gives classes + rotor_heads x 7 outputs, and the loss weights of the
  // heads' two terms.
  int rotor_heads = 0;
  float rotor_condition_weight = 1.0f, effectiveness_weight = 1.0f;
  // When set and true, fit() returns after the batch in progress (the cut epoch
  // gets no report): a SIGINT stops training within one batch, not one epoch.
  const std::atomic<bool>* stop = nullptr;
  BatchCallback on_batch;  // optional; it only observes, so results do not depend on it
};

struct EpochReport {
  int epoch = 0;          // 1-based, counting every epoch this trainer ran
  double loss = 0;        // weighted mean over the epoch, as the batches saw it
  double accuracy = 0;    // fraction of samples whose argmax was right, before their batch's update
  double seconds = 0;     // wall time of the epoch
};

// Return false to stop training after this epoch.
using EpochCallback = std::function<bool(const EpochReport&)>;

struct Evaluation {
  double loss = 0;      // weighted mean cross-entropy (weights as in training; with heads, head_loss)
  double accuracy = 0;  // unweighted fraction right
  std::size_t samples = 0;
  // With per-rotor heads: the fraction of rotor-samples whose condition's
  // argmax was right, and the mean absolute error of the effectiveness.
  double rotor_accuracy = 0, effectiveness_mae = 0;
};

class Trainer {
 public:
  // The network must outlive the trainer. Throws std::invalid_argument on bad options.
  Trainer(Network& network, TrainerOptions options);
  ~Trainer();
  Trainer(const Trainer&) = delete;
  Trainer& operator=(const Trainer&) = delete;

  // options.epochs epochs (fewer when the callback says stop); one report per epoch run.
  // Throws std::invalid_argument when the data set does not fit the network.
  std::vector<EpochReport> fit(const Dataset& train, const EpochCallback& on_epoch = {});
  [[nodiscard]] Evaluation evaluate(const Dataset& data);
  // N x outputs: the class probabilities, with per-rotor heads followed by the
  // heads' (activate()).
  [[nodiscard]] std::vector<float> predict_all(const Dataset& data);
  const Heads& heads() const noexcept { return heads_; }

  Optimizer& optimizer() noexcept { return optimizer_; }
  const TrainerOptions& options() const noexcept { return options_; }

 private:
  struct SliceTotals {
    double loss = 0, weight = 0;
    std::int64_t correct = 0;
    void add(const SliceTotals& o) noexcept { loss += o.loss, weight += o.weight, correct += o.correct; }
  };
  struct Batch {
    const Dataset* data = nullptr;
    const int* indices = nullptr;
    int n = 0;
    double weight = 0;  // sum of the loss weights
  };

  void check(const Dataset& data) const;
  const float* class_weights() const noexcept;
  SliceTotals train_batch(const Dataset& data, const int* indices, int n);
  void train_shard(int thread, int shard) noexcept;
  void gather(Workspace& ws, const Dataset& data, const int* indices, std::size_t first, int n) const noexcept;
  // fn(workspace, first sample, count) after the forward pass of each chunk of `data`.
  void forward_chunks(const Dataset& data, const std::function<void(Workspace&, std::size_t, int)>& fn);

  Network& net_;
  TrainerOptions options_;
  Heads heads_;
  Optimizer optimizer_;
  int threads_, capacity_;
  std::unique_ptr<WorkerPool> pool_;
  std::vector<Workspace> workspaces_;            // per thread
  std::vector<std::vector<float>> grad_logits_;  // per thread, capacity x outputs
  std::vector<std::vector<float>> shard_grads_;  // per shard
  std::vector<SliceTotals> shard_totals_;
  std::vector<float> grads_;                     // the batch's gradient
  std::function<void(int)> shard_job_;
  Batch batch_;
  int epochs_done_ = 0;
};

}  // namespace rotorguard::cnn
