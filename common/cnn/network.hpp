// A small 1D convolutional network for IMU windows (C channels x T samples,
// channel-major [c][t]) that ends in K class logits; loss.hpp has the softmax
// cross-entropy, trainer.hpp the training loop.
//
// Deterministic: weights come from a seed (random.hpp draws, the same on every
// standard library), no kernel reorders a sum between calls, and every sample of
// a batch is computed exactly as it would be alone (aligned.hpp), so forward() on
// a batch, predict() on one window and another instance with the same parameters
// give bit-identical logits on one machine and build.
//
// Initialisation: Conv1D and Dense weights uniform, He (limit sqrt(6 / fan_in))
// when the next layer is ReLU, Glorot/Xavier (limit sqrt(6 / (fan_in + fan_out)))
// otherwise, fan_in = in_channels * kernel (Dense: inputs), fan_out = filters *
// kernel (Dense: units); biases 0. Layers draw in spec order from
// std::mt19937_64(seed).
//
// Threads: const methods may run concurrently, each caller with its own
// Workspace. predict(), forward(x, n) and backward(grad) use scratch inside the
// instance: one instance per thread (copies are cheap and share the layers).
//
// Scalar is float for use; BasicNetwork<double> is the same code for the
// gradient checks.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cnn/aligned.hpp"
#include "cnn/layer_spec.hpp"

namespace rotorguard::cnn {

// One parameter tensor: its place in flat_parameters().
struct ParamInfo {
  std::string name;        // "<layer index>.<kind>.weight" / ".bias", e.g. "0.conv1d.weight"
  std::vector<int> shape;  // Conv1D weight [filters][in_channels][kernel], Dense weight [units][inputs], bias [n]
  std::size_t offset = 0;  // first scalar in flat_parameters()
  std::size_t size = 0;    // product of shape
};

template <typename Scalar>
class Layer;
template <typename Scalar>
class BasicNetwork;

// Activations of up to capacity() samples for one thread's forward and backward pass.
template <typename Scalar>
class BasicWorkspace {
 public:
  BasicWorkspace() = default;
  int capacity() const noexcept { return capacity_; }
  // Where sample i's input window goes (in_channels x window scalars).
  Scalar* input(int i) noexcept { return activations_.front().data() + std::size_t(i) * strides_.front(); }
  // Sample i's output of layer `layer` (layer_count() - 1: the logits).
  const Scalar* output(int layer, int i) const noexcept {
    return activations_[std::size_t(layer) + 1].data() + std::size_t(i) * strides_[std::size_t(layer) + 1];
  }
  const Scalar* logits(int i) const noexcept { return output(static_cast<int>(activations_.size()) - 2, i); }

 private:
  friend class BasicNetwork<Scalar>;
  int capacity_ = 0;
  std::vector<int> strides_;                      // per-sample stride of each activation
  std::vector<AlignedVector<Scalar>> activations_;  // [0] input, [i + 1] output of layer i
  AlignedVector<Scalar> grad_a_, grad_b_;         // dLoss/dactivation, ping-pong
  AlignedVector<Scalar> scratch_;                 // im2col columns
};

template <typename Scalar>
class BasicNetwork {
 public:
  using Workspace = BasicWorkspace<Scalar>;

  // Throws std::invalid_argument when a layer does not fit (the message names it)
  // or the last layer does not give `classes` values.
  BasicNetwork(NetworkSpec spec, int in_channels, int window, int classes, std::uint64_t seed);

  const NetworkSpec& spec() const noexcept { return spec_; }
  int in_channels() const noexcept { return in_channels_; }
  int window() const noexcept { return window_; }
  int classes() const noexcept { return classes_; }
  int input_size() const noexcept { return in_channels_ * window_; }
  int layer_count() const noexcept { return static_cast<int>(layers_.size()); }
  [[nodiscard]] Shape output_shape(int layer) const;

  // Parameters: every tensor in one flat vector (layer order, weight then bias).
  const std::vector<ParamInfo>& parameters() const noexcept { return info_; }
  std::size_t parameter_count() const noexcept { return params_.size(); }
  [[nodiscard]] std::vector<Scalar> flat_parameters() const;
  // Throws std::invalid_argument when the size differs from parameter_count().
  void set_flat_parameters(const std::vector<Scalar>& values);
  const Scalar* parameter_data() const noexcept { return params_.data(); }
  Scalar* parameter_data() noexcept { return params_.data(); }

  // The layers with output shapes, parameter and multiply-add counts.
  [[nodiscard]] std::string describe() const;
  // Multiply-adds of one window's forward pass (Conv1D and Dense; pooling and
  // activations add about one operation per element on top).
  [[nodiscard]] std::int64_t flops_per_sample() const noexcept;

  // n windows (n x in_channels x window) -> n x classes logits. Keeps the
  // activations for backward(); grows its workspace when n grows.
  [[nodiscard]] std::vector<Scalar> forward(const Scalar* x, int n);
  // Adds dLoss/dparameters of the last forward(x, n) to gradients(); grad_logits
  // is n x classes. With grad_input, also writes dLoss/dx (n x in_channels x window).
  void backward(const Scalar* grad_logits, Scalar* grad_input = nullptr);
  const std::vector<Scalar>& gradients() const noexcept { return grads_; }
  void zero_gradients() noexcept;

  // The live path: class probabilities (softmax of the logits) of ONE window,
  // in_channels x window scalars [c][t] -> classes scalars. Allocates nothing;
  // uses this instance's scratch, so one instance per thread.
  void predict(const Scalar* window, Scalar* probabilities) noexcept;
  // The same window's logits (before the softmax).
  void predict_logits(const Scalar* window, Scalar* logits) noexcept;

  // Batched passes on an explicit workspace (the trainer: one per thread).
  [[nodiscard]] Workspace make_workspace(int capacity) const;
  // Logits of ws.input(0 .. n-1) into ws; n <= ws.capacity().
  void forward(Workspace& ws, int n) const noexcept;
  // After forward(ws, n): grad_logits n x classes (packed); adds dLoss/dparameters
  // to grad_params (parameter_count() scalars); writes dLoss/dinput to
  // grad_input (packed, n x input_size()) unless it is nullptr.
  void backward(Workspace& ws, int n, const Scalar* grad_logits, Scalar* grad_params,
                Scalar* grad_input) const noexcept;

 private:
  NetworkSpec spec_;
  int in_channels_, window_, classes_;
  std::vector<std::shared_ptr<const Layer<Scalar>>> layers_;
  std::vector<std::size_t> offsets_;  // each layer's first parameter
  std::vector<ParamInfo> info_;
  AlignedVector<Scalar> params_;
  std::vector<Scalar> grads_;
  Workspace predict_ws_, batch_ws_;
  int batch_n_ = 0;
};

using Network = BasicNetwork<float>;
using Workspace = BasicWorkspace<float>;

extern template class BasicNetwork<float>;
extern template class BasicNetwork<double>;

}  // namespace rotorguard::cnn
