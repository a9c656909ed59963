#include "cnn/network.hpp"

#include <algorithm>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <utility>

#include "cnn/layers.hpp"
#include "cnn/loss.hpp"

namespace rotorguard::cnn {

template <typename S>
BasicNetwork<S>::BasicNetwork(NetworkSpec spec, int in_channels, int window, int classes, std::uint64_t seed)
    : spec_(std::move(spec)), in_channels_(in_channels), window_(window), classes_(classes) {
  if (in_channels < 1 || window < 1 || classes < 1)
    throw std::invalid_argument("network: in_channels, window and classes must be >= 1");
  if (spec_.empty()) throw std::invalid_argument("network: no layers");
  Shape shape{in_channels, window};
  std::size_t offset = 0;
  for (std::size_t i = 0; i < spec_.size(); ++i) {
    std::unique_ptr<Layer<S>> layer;
    try {
      layer = make_layer<S>(spec_[i], shape, classes);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("network layer " + std::to_string(i) + ", " + e.what());
    }
    offsets_.push_back(offset);
    for (ParamInfo p : layer->parameter_info(std::to_string(i) + "." + to_string(spec_[i].kind))) {
      p.offset += offset;
      info_.push_back(std::move(p));
    }
    offset += layer->parameter_count();
    shape = layer->out_shape();
    layers_.push_back(std::move(layer));
  }
  if (shape.size() != classes)
    throw std::invalid_argument("network: the last layer gives " + std::to_string(shape.size()) + " values, not " +
                                std::to_string(classes) + " class logits");
  params_.assign(offset, S(0));
  grads_.assign(offset, S(0));
  std::mt19937_64 rng(seed);
  for (std::size_t i = 0; i < layers_.size(); ++i) {
    const bool feeds_relu = i + 1 < spec_.size() && spec_[i + 1].kind == LayerKind::kReLU;
    layers_[i]->initialise(params_.data() + offsets_[i], rng, feeds_relu);
  }
  predict_ws_ = make_workspace(1);
}

template <typename S>
Shape BasicNetwork<S>::output_shape(int layer) const {
  return layers_.at(std::size_t(layer))->out_shape();
}

template <typename S>
std::vector<S> BasicNetwork<S>::flat_parameters() const {
  return std::vector<S>(params_.begin(), params_.end());
}

template <typename S>
void BasicNetwork<S>::set_flat_parameters(const std::vector<S>& values) {
  if (values.size() != params_.size())
    throw std::invalid_argument("network: " + std::to_string(values.size()) + " parameters given, the network has " +
                                std::to_string(params_.size()));
  std::copy(values.begin(), values.end(), params_.begin());
}

template <typename S>
std::string BasicNetwork<S>::describe() const {
  std::string out;
  char line[160];
  const auto row = [&](const std::string& index, const std::string& name, Shape shape, std::size_t params,
                       std::int64_t macs) {
    const std::string dims = std::to_string(shape.channels) + (shape.length > 1 ? " x " + std::to_string(shape.length) : "");
    std::snprintf(line, sizeof line, "%-3s %-28s %-12s %10zu %12lld\n", index.c_str(), name.c_str(), dims.c_str(), params,
                  static_cast<long long>(macs));
    out += line;
  };
  std::snprintf(line, sizeof line, "%-3s %-28s %-12s %10s %12s\n", "#", "layer", "output", "params", "mult-adds");
  out += line;
  row("", "input", Shape{in_channels_, window_}, 0, 0);
  for (std::size_t i = 0; i < layers_.size(); ++i)
    row(std::to_string(i), to_string(spec_[i]), layers_[i]->out_shape(), layers_[i]->parameter_count(),
        layers_[i]->multiply_adds());
  std::snprintf(line, sizeof line, "total: %zu parameters, %lld multiply-adds per window\n", params_.size(),
                static_cast<long long>(flops_per_sample()));
  out += line;
  return out;
}

template <typename S>
std::int64_t BasicNetwork<S>::flops_per_sample() const noexcept {
  std::int64_t total = 0;
  for (const auto& layer : layers_) total += layer->multiply_adds();
  return total;
}

template <typename S>
std::vector<S> BasicNetwork<S>::forward(const S* x, int n) {
  if (batch_ws_.capacity() < n) batch_ws_ = make_workspace(n);
  for (int i = 0; i < n; ++i) std::copy(x + std::size_t(i) * input_size(), x + std::size_t(i + 1) * input_size(), batch_ws_.input(i));
  forward(batch_ws_, n);
  batch_n_ = n;
  std::vector<S> logits(std::size_t(n) * classes_);
  for (int i = 0; i < n; ++i) std::copy(batch_ws_.logits(i), batch_ws_.logits(i) + classes_, logits.begin() + std::size_t(i) * classes_);
  return logits;
}

template <typename S>
void BasicNetwork<S>::backward(const S* grad_logits, S* grad_input) {
  backward(batch_ws_, batch_n_, grad_logits, grads_.data(), grad_input);
}

template <typename S>
void BasicNetwork<S>::zero_gradients() noexcept {
  std::fill(grads_.begin(), grads_.end(), S(0));
}

template <typename S>
void BasicNetwork<S>::predict(const S* window, S* probabilities) noexcept {
  std::copy(window, window + input_size(), predict_ws_.input(0));
  forward(predict_ws_, 1);
  softmax(predict_ws_.logits(0), classes_, probabilities);
}

template <typename S>
void BasicNetwork<S>::predict_logits(const S* window, S* logits) noexcept {
  std::copy(window, window + input_size(), predict_ws_.input(0));
  forward(predict_ws_, 1);
  std::copy(predict_ws_.logits(0), predict_ws_.logits(0) + classes_, logits);
}

template <typename S>
BasicWorkspace<S> BasicNetwork<S>::make_workspace(int capacity) const {
  Workspace ws;
  ws.capacity_ = capacity;
  ws.strides_.push_back(padded_stride(input_size()));
  std::size_t scratch = 0;
  for (const auto& layer : layers_) {
    ws.strides_.push_back(layer->out_stride());
    scratch = std::max(scratch, layer->scratch_size());
  }
  for (int stride : ws.strides_) ws.activations_.emplace_back(std::size_t(capacity) * stride, S(0));
  const std::size_t widest = std::size_t(*std::max_element(ws.strides_.begin(), ws.strides_.end())) * capacity;
  ws.grad_a_.assign(widest, S(0));
  ws.grad_b_.assign(widest, S(0));
  ws.scratch_.assign(std::max<std::size_t>(scratch, 1), S(0));
  return ws;
}

template <typename S>
void BasicNetwork<S>::forward(Workspace& ws, int n) const noexcept {
  for (std::size_t i = 0; i < layers_.size(); ++i)
    layers_[i]->forward(params_.data() + offsets_[i], ws.activations_[i].data(), ws.activations_[i + 1].data(), n,
                        ws.scratch_.data());
}

template <typename S>
void BasicNetwork<S>::backward(Workspace& ws, int n, const S* grad_logits, S* grad_params, S* grad_input) const noexcept {
  S* grad_out = ws.grad_a_.data();
  S* grad_in = ws.grad_b_.data();
  const std::size_t logit_stride = std::size_t(ws.strides_.back());
  for (int i = 0; i < n; ++i)
    std::copy(grad_logits + std::size_t(i) * classes_, grad_logits + std::size_t(i + 1) * classes_,
              grad_out + i * logit_stride);
  for (std::size_t l = layers_.size(); l-- > 0;) {
    const bool want_grad_in = l > 0 || grad_input != nullptr;
    layers_[l]->backward({params_.data() + offsets_[l], ws.activations_[l].data(), ws.activations_[l + 1].data(),
                          grad_out, want_grad_in ? grad_in : nullptr, grad_params + offsets_[l], n, ws.scratch_.data()});
    std::swap(grad_out, grad_in);
  }
  if (grad_input == nullptr) return;
  const std::size_t input_stride = std::size_t(ws.strides_.front());
  for (int i = 0; i < n; ++i)
    std::copy(grad_out + i * input_stride, grad_out + i * input_stride + input_size(),
              grad_input + std::size_t(i) * input_size());
}

template class BasicNetwork<float>;
template class BasicNetwork<double>;

}  // namespace rotorguard::cnn
