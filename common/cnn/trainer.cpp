#include "cnn/trainer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>

#include "cnn/loss.hpp"
#include "cnn/random.hpp"
#include "cnn/worker_pool.hpp"

namespace rotorguard::cnn {
namespace {

int argmax(const float* v, int n) noexcept { return static_cast<int>(std::max_element(v, v + n) - v); }

const TrainerOptions& checked(const TrainerOptions& o, const Network& net) {
  if (o.batch_size < 1 || o.epochs < 0 || o.threads < 1 || o.shards < 1)
    throw std::invalid_argument("trainer: batch_size, threads and shards must be >= 1, epochs >= 0");
  if (o.rotor_heads != 0 && o.rotor_heads != kMaxRotorHeads)
    throw std::invalid_argument("trainer: rotor_heads is 0 or " + std::to_string(kMaxRotorHeads));
  const int classes = net.classes() - o.rotor_heads * (kRotorConditions + 1);
  if (classes < 1)
    throw std::invalid_argument("trainer: " + std::to_string(net.classes()) + " outputs leave no class beside the rotor heads");
  if (!o.class_weights.empty() && static_cast<int>(o.class_weights.size()) != classes)
    throw std::invalid_argument("trainer: " + std::to_string(o.class_weights.size()) + " class weights for " +
                                std::to_string(classes) + " classes");
  if (std::any_of(o.class_weights.begin(), o.class_weights.end(), [](float w) { return !(w >= 0.0f); }))
    throw std::invalid_argument("trainer: class weights must be >= 0");
  return o;
}

}  // namespace

Trainer::Trainer(Network& network, TrainerOptions options)
    : net_(network),
      options_(checked(options, network)),
      heads_{network.classes() - options_.rotor_heads * (kRotorConditions + 1), options_.rotor_heads,
             options_.rotor_condition_weight, options_.effectiveness_weight},
      optimizer_(options_.optimizer, network.parameter_count()),
      threads_(std::min(options_.threads, options_.shards)),
      capacity_((options_.batch_size + options_.shards - 1) / options_.shards),
      pool_(std::make_unique<WorkerPool>(threads_)),
      shard_grads_(std::size_t(options_.shards), std::vector<float>(network.parameter_count())),
      shard_totals_(std::size_t(options_.shards)),
      grads_(network.parameter_count()) {
  for (int t = 0; t < threads_; ++t) {
    workspaces_.push_back(net_.make_workspace(capacity_));
    grad_logits_.emplace_back(std::size_t(capacity_) * net_.classes());
  }
  shard_job_ = [this](int thread) {
    for (int s = thread; s < options_.shards; s += threads_) train_shard(thread, s);
  };
}

Trainer::~Trainer() = default;

void Trainer::check(const Dataset& d) const {
  const std::size_t n = d.size();
  if (d.channels != net_.in_channels() || d.window != net_.window() || d.classes != heads_.classes)
    throw std::invalid_argument("dataset: " + std::to_string(d.channels) + " x " + std::to_string(d.window) + ", " +
                                std::to_string(d.classes) + " classes; the network takes " +
                                std::to_string(net_.in_channels()) + " x " + std::to_string(net_.window()) + ", " +
                                std::to_string(heads_.classes) + " classes");
  if (heads_.rotors > 0 && d.rotors.size() != n)
    throw std::invalid_argument("dataset: per-rotor heads need one rotor truth per sample, it has " +
                                std::to_string(d.rotors.size()) + " for " + std::to_string(n));
  if (heads_.rotors > 0 && std::any_of(d.rotors.begin(), d.rotors.end(), [](const RotorTruth& t) {
        return std::any_of(t.condition.begin(), t.condition.end(), [](std::uint8_t c) { return c >= kRotorConditions; });
      }))
    throw std::invalid_argument("dataset: a rotor condition is outside [0, 6)");
  if (d.fill && !d.x.empty()) throw std::invalid_argument("dataset: both x and fill: give one of them");
  if (!d.fill && d.x.size() != n * std::size_t(d.channels) * d.window)
    throw std::invalid_argument("dataset: x holds " + std::to_string(d.x.size()) + " values for " + std::to_string(n) +
                                " windows");
  if (!d.weight.empty() && d.weight.size() != n) throw std::invalid_argument("dataset: weight is not one per sample");
  if (std::any_of(d.y.begin(), d.y.end(), [&](int y) { return y < 0 || y >= d.classes; }))
    throw std::invalid_argument("dataset: a label is outside [0, classes)");
}

const float* Trainer::class_weights() const noexcept {
  return options_.class_weights.empty() ? nullptr : options_.class_weights.data();
}

std::vector<EpochReport> Trainer::fit(const Dataset& data, const EpochCallback& on_epoch) {
  check(data);
  std::vector<EpochReport> history;
  history.reserve(std::size_t(options_.epochs));
  std::vector<int> order(data.size());
  for (int e = 0; e < options_.epochs; ++e) {
    const auto start = std::chrono::steady_clock::now();
    std::iota(order.begin(), order.end(), 0);
    std::mt19937_64 rng(options_.seed + 0x9E3779B97F4A7C15ull * std::uint64_t(epochs_done_));
    shuffle(order, rng);
    SliceTotals epoch;
    const std::size_t batch = std::size_t(options_.batch_size);
    BatchReport progress;
    progress.epoch = epochs_done_ + 1;
    progress.batches = static_cast<int>((order.size() + batch - 1) / batch);
    for (std::size_t b = 0; b < order.size(); b += batch) {
      if (options_.stop != nullptr && options_.stop->load(std::memory_order_relaxed)) return history;
      const int n = static_cast<int>(std::min(batch, order.size() - b));
      epoch.add(train_batch(data, order.data() + b, n));
      if (options_.on_batch) {
        ++progress.batch;
        progress.loss = epoch.weight > 0 ? epoch.loss / epoch.weight : 0.0;
        progress.accuracy = double(epoch.correct) / double(b + std::size_t(n));
        progress.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        options_.on_batch(progress);
      }
    }
    ++epochs_done_;
    EpochReport report;
    report.epoch = epochs_done_;
    report.loss = epoch.weight > 0 ? epoch.loss / epoch.weight : 0.0;
    report.accuracy = order.empty() ? 0.0 : double(epoch.correct) / double(order.size());
    report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    history.push_back(report);
    if (on_epoch && !on_epoch(report)) break;
  }
  return history;
}

Trainer::SliceTotals Trainer::train_batch(const Dataset& data, const int* indices, int n) {
  const float* sample_weights = data.weight.empty() ? nullptr : data.weight.data();
  double weight = 0;
  for (int i = 0; i < n; ++i) weight += loss_weight(sample_weights, class_weights(), indices[i], data.y[indices[i]]);
  batch_ = {&data, indices, n, weight};
  pool_->run(shard_job_);
  SliceTotals totals;
  std::copy(shard_grads_[0].begin(), shard_grads_[0].end(), grads_.begin());
  for (int s = 0; s < options_.shards; ++s) {
    totals.add(shard_totals_[std::size_t(s)]);
    if (s == 0) continue;
    const std::vector<float>& g = shard_grads_[std::size_t(s)];
    for (std::size_t i = 0; i < grads_.size(); ++i) grads_[i] += g[i];
  }
  if (weight > 0) optimizer_.step(net_.parameter_data(), grads_.data());
  return totals;
}

void Trainer::train_shard(int thread, int shard) noexcept {
  const Batch& b = batch_;
  const int first = static_cast<int>(std::int64_t(b.n) * shard / options_.shards);
  const int count = static_cast<int>(std::int64_t(b.n) * (shard + 1) / options_.shards) - first;
  std::vector<float>& grad = shard_grads_[std::size_t(shard)];
  SliceTotals& totals = shard_totals_[std::size_t(shard)];
  std::fill(grad.begin(), grad.end(), 0.0f);
  totals = {};
  if (count == 0) return;
  Workspace& ws = workspaces_[std::size_t(thread)];
  float* grad_logits = grad_logits_[std::size_t(thread)].data();
  const int outputs = net_.classes();
  const float* sample_weights = b.data->weight.empty() ? nullptr : b.data->weight.data();
  gather(ws, *b.data, b.indices, std::size_t(first), count);
  net_.forward(ws, count);
  for (int i = 0; i < count; ++i) {
    const int j = b.indices[first + i];
    const int label = b.data->y[std::size_t(j)];
    const float w = loss_weight(sample_weights, class_weights(), j, label);
    const float scale = b.weight > 0 ? static_cast<float>(w / b.weight) : 0.0f;
    const RotorTruth* truth = heads_.rotors > 0 ? &b.data->rotors[std::size_t(j)] : nullptr;
    totals.loss += double(w) * head_loss(ws.logits(i), heads_, label, truth, grad_logits + std::size_t(i) * outputs, scale);
    totals.weight += w;
    totals.correct += argmax(ws.logits(i), heads_.classes) == label;
  }
  net_.backward(ws, count, grad_logits, grad.data(), nullptr);
}

void Dataset::window_into(std::size_t i, float* out) const {
  if (fill) return fill(i, out);
  const float* w = sample(i);
  std::copy(w, w + std::size_t(channels) * window, out);
}

void Trainer::gather(Workspace& ws, const Dataset& data, const int* indices, std::size_t first, int n) const noexcept {
  for (int i = 0; i < n; ++i) data.window_into(indices != nullptr ? std::size_t(indices[first + i]) : first + i, ws.input(i));
}

void Trainer::forward_chunks(const Dataset& data, const std::function<void(Workspace&, std::size_t, int)>& fn) {
  check(data);
  const std::size_t chunks = (data.size() + capacity_ - 1) / capacity_;
  const std::function<void(int)> job = [&](int thread) {
    Workspace& ws = workspaces_[std::size_t(thread)];
    for (std::size_t c = std::size_t(thread); c < chunks; c += std::size_t(threads_)) {
      const std::size_t first = c * capacity_;
      const int count = static_cast<int>(std::min<std::size_t>(capacity_, data.size() - first));
      gather(ws, data, nullptr, first, count);
      net_.forward(ws, count);
      fn(ws, first, count);
    }
  };
  pool_->run(job);
}

Evaluation Trainer::evaluate(const Dataset& data) {
  std::vector<double> loss(data.size()), weight(data.size()), rotor_error(data.size());
  std::vector<char> right(data.size()), rotors_right(data.size());
  const float* sample_weights = data.weight.empty() ? nullptr : data.weight.data();
  const int classes = heads_.classes;
  forward_chunks(data, [&](Workspace& ws, std::size_t first, int count) {
    for (int i = 0; i < count; ++i) {
      const std::size_t j = first + std::size_t(i);
      const RotorTruth* truth = heads_.rotors > 0 ? &data.rotors[j] : nullptr;
      weight[j] = loss_weight(sample_weights, class_weights(), static_cast<int>(j), data.y[j]);
      loss[j] = weight[j] * head_loss(ws.logits(i), heads_, data.y[j], truth);
      right[j] = argmax(ws.logits(i), classes) == data.y[j];
      for (int r = 0; r < heads_.rotors; ++r) {
        rotors_right[j] += rotor_condition_of(ws.logits(i), heads_, r) == truth->condition[std::size_t(r)];
        const float z = ws.logits(i)[heads_.effectiveness(r)];
        rotor_error[j] += std::abs(1.0f / (1.0f + std::exp(-z)) - truth->effectiveness_of(r));
      }
    }
  });
  Evaluation e;
  e.samples = data.size();
  double total_weight = 0;
  for (std::size_t j = 0; j < data.size(); ++j) {
    e.loss += loss[j];
    total_weight += weight[j];
    e.accuracy += right[j];
    e.rotor_accuracy += rotors_right[j];
    e.effectiveness_mae += rotor_error[j];
  }
  if (heads_.rotors > 0 && data.size() > 0) {
    e.rotor_accuracy /= double(data.size()) * heads_.rotors;
    e.effectiveness_mae /= double(data.size()) * heads_.rotors;
  }
  e.loss = total_weight > 0 ? e.loss / total_weight : 0.0;
  e.accuracy = data.size() > 0 ? e.accuracy / double(data.size()) : 0.0;
  return e;
}

std::vector<float> Trainer::predict_all(const Dataset& data) {
  const int outputs = net_.classes();
  std::vector<float> probabilities(data.size() * std::size_t(outputs));
  forward_chunks(data, [&](Workspace& ws, std::size_t first, int count) {
    for (int i = 0; i < count; ++i) activate(ws.logits(i), heads_, probabilities.data() + (first + i) * outputs);
  });
  return probabilities;
}

}  // namespace rotorguard::cnn
