#include "cnn/streaming.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rotorguard::cnn {
namespace {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Vector = Eigen::Matrix<float, Eigen::Dynamic, 1>;

[[noreturn]] void refuse(int layer, const LayerSpec& spec, const std::string& why) {
  throw std::invalid_argument("layer " + std::to_string(layer) + " " + to_string(spec) +
                              ": cannot stream exactly: " + why);
}

}  // namespace

StreamingNetwork::StreamingNetwork(const Network& net, int rotor_heads)
    : StreamingNetwork(std::vector<const Network*>{&net}, rotor_heads) {}

StreamingNetwork::StreamingNetwork(const std::vector<const Network*>& members, int rotor_heads) {
  if (members.empty()) throw std::invalid_argument("streaming: no network");
  const Network& first = *members.front();
  in_channels_ = first.in_channels();
  classes_ = first.classes();
  window_ = first.window();
  series_.push_back({in_channels_, 1, 0});  // the input, shared by every member
  std::vector<float> weights;
  for (std::size_t m = 0; m < members.size(); ++m) {
    const Network& net = *members[m];
    if (net.in_channels() != in_channels_ || net.classes() != first.classes() || net.window() != window_) {
      throw std::invalid_argument("streaming: ensemble member " + std::to_string(m + 1) + " reads " +
                                  std::to_string(net.in_channels()) + " x " + std::to_string(net.window()) + " into " +
                                  std::to_string(net.classes()) + " classes, the first " +
                                  std::to_string(in_channels_) + " x " + std::to_string(window_) + " into " +
                                  std::to_string(first.classes()));
    }
    add_member(net, weights);
  }
  if (rotor_heads != 0 && rotor_heads != kMaxRotorHeads)
    throw std::invalid_argument("streaming: rotor heads are 0 or " + std::to_string(kMaxRotorHeads));
  heads_.rotors = rotor_heads;
  heads_.classes = classes_ - rotor_heads * (kRotorConditions + 1);
  if (heads_.classes < 1)
    throw std::invalid_argument("streaming: " + std::to_string(classes_) + " outputs leave no class beside the rotor heads");
  classes_ = heads_.classes;
  for (Series& s : series_) {
    s.offset = ring_floats_;
    ring_floats_ += padded_stride(s.channels * s.history);
  }
  weights_.assign(weights.begin(), weights.end());
}

void StreamingNetwork::add_member(const Network& net, std::vector<float>& weights) {
  const NetworkSpec& spec = net.spec();
  const float* params = net.parameter_data();
  const std::size_t first_op = ops_.size();
  int receptive_field = 1;
  bool has_time = true;
  std::int64_t period = 1;  // input samples between two columns of the current series
  std::size_t param_at = 0;
  for (int i = 0; i < static_cast<int>(spec.size()); ++i) {
    const LayerSpec& l = spec[static_cast<std::size_t>(i)];
    const Shape in = i == 0 ? Shape{in_channels_, window_} : net.output_shape(i - 1);
    const Shape out = net.output_shape(i);
    const int from = i == 0 ? 0 : static_cast<int>(series_.size()) - 1;
    Op op{};
    op.in = from;
    const auto reads_back = [&](std::int64_t lag) {
      Series& s = series_[static_cast<std::size_t>(from)];
      s.history = static_cast<int>(std::max<std::int64_t>(s.history, lag + 1));
      receptive_field += static_cast<int>(lag);
    };
    switch (l.kind) {
      case LayerKind::kConv1D: {
        if (!has_time) refuse(i, l, "a conv1d after the time axis was dropped");
        if (!l.causal) refuse(i, l, "a centred conv1d reads samples ahead of the newest");
        op.kind = OpKind::kConv;
        op.taps = l.kernel;
        op.lag = static_cast<int>(period * l.dilation);
        reads_back(std::int64_t(l.kernel - 1) * op.lag);
        // The network's [filter][channel][tap] as [filter][tap][channel]: one
        // gathered column of taps x channels per output column.
        op.weight = weights.size();
        for (int f = 0; f < l.filters; ++f)
          for (int k = 0; k < l.kernel; ++k)
            for (int c = 0; c < in.channels; ++c)
              weights.push_back(params[param_at + (std::size_t(f) * in.channels + c) * l.kernel + k]);
        param_at += std::size_t(l.filters) * in.channels * l.kernel;
        op.bias = weights.size();
        weights.insert(weights.end(), params + param_at, params + param_at + l.filters);
        param_at += std::size_t(l.filters);
        multiply_adds_ += std::int64_t(l.filters) * l.kernel * in.channels;
        gather_floats_ = std::max(gather_floats_, std::size_t(l.kernel) * in.channels);
        break;
      }
      case LayerKind::kAvgPool1D:
      case LayerKind::kMaxPool1D: {
        if (!has_time) refuse(i, l, "a pool after the time axis was dropped");
        const int stride = l.stride > 0 ? l.stride : l.size;
        if ((in.length - l.size) % stride != 0)
          refuse(i, l, "its windows do not end at the newest sample: (length " + std::to_string(in.length) +
                           " - size " + std::to_string(l.size) + ") is not a multiple of stride " +
                           std::to_string(stride));
        op.kind = l.kind == LayerKind::kAvgPool1D ? OpKind::kAvgPool : OpKind::kMaxPool;
        op.taps = l.size;
        op.lag = static_cast<int>(period);
        reads_back(std::int64_t(l.size - 1) * period);
        period *= stride;
        break;
      }
      case LayerKind::kLastStep:
        if (!has_time) refuse(i, l, "the time axis was already dropped");
        op.kind = OpKind::kLastStep;
        has_time = false;
        break;
      case LayerKind::kGlobalAvgPool:
        refuse(i, l, "the mean over the window depends on where the window starts (the causal padding); "
                     "end the time axis with last_step");
      case LayerKind::kFlatten:
        refuse(i, l, "flatten depends on where the window starts; end the time axis with last_step");
      case LayerKind::kDense: {
        if (has_time) refuse(i, l, "a dense layer on a time axis; drop it with last_step first");
        op.kind = OpKind::kDense;
        const std::size_t n = std::size_t(out.channels) * in.channels;
        op.weight = weights.size();
        weights.insert(weights.end(), params + param_at, params + param_at + n);
        param_at += n;
        op.bias = weights.size();
        weights.insert(weights.end(), params + param_at, params + param_at + out.channels);
        param_at += std::size_t(out.channels);
        multiply_adds_ += std::int64_t(n);
        break;
      }
      case LayerKind::kReLU:
      case LayerKind::kTanh: {
        const Activation a = l.kind == LayerKind::kReLU ? Activation::kReLU : Activation::kTanh;
        if (ops_.size() > first_op && (ops_.back().kind == OpKind::kConv || ops_.back().kind == OpKind::kDense) &&
            ops_.back().activation == Activation::kNone) {
          ops_.back().activation = a;  // in place on the column the conv1d or dense just wrote
          continue;
        }
        op.kind = l.kind == LayerKind::kReLU ? OpKind::kReLU : OpKind::kTanh;
        break;
      }
      case LayerKind::kMultiply:
        op.kind = OpKind::kMultiply;
        break;
    }
    op.out = static_cast<int>(series_.size());
    series_.push_back({out.channels, 1, 0});
    ops_.push_back(op);
  }
  if (param_at != net.parameter_count()) throw std::logic_error("streaming: parameters not all consumed");
  if (has_time) refuse(static_cast<int>(spec.size()) - 1, spec.back(), "the network does not end its time axis");
  if (receptive_field > window_)
    throw std::invalid_argument("cannot stream exactly: the receptive field (" + std::to_string(receptive_field) +
                                " samples) is longer than the window (" + std::to_string(window_) +
                                "): the window's padding would reach the output");
  receptive_field_ = std::max(receptive_field_, receptive_field);
  outputs_.push_back(static_cast<int>(series_.size()) - 1);
}

StreamingNetwork::State StreamingNetwork::make_state() const {
  State s;
  s.own_.assign(std::max<std::size_t>(ring_floats_, 1), 0.0f);
  s.rings_ = s.own_.data();  // a moved vector keeps its buffer
  s.gather_.assign(std::max<std::size_t>(gather_floats_, 1), 0.0f);
  return s;
}

StreamingNetwork::State StreamingNetwork::make_state(float* storage) const {
  State s;
  s.rings_ = storage;
  std::fill(storage, storage + ring_floats_, 0.0f);
  s.gather_.assign(std::max<std::size_t>(gather_floats_, 1), 0.0f);
  return s;
}

void StreamingNetwork::reset(State& s) const noexcept {
  std::fill(s.rings_, s.rings_ + ring_floats_, 0.0f);
  s.t_ = 0;
}

const float* StreamingNetwork::column(const State& s, int series, std::int64_t lag) const noexcept {
  const Series& r = series_[static_cast<std::size_t>(series)];
  const std::int64_t slot = ((s.t_ - lag) % r.history + r.history) % r.history;
  return s.rings_ + r.offset + std::size_t(slot) * r.channels;
}

float* StreamingNetwork::newest(State& s, int series) const noexcept {
  const Series& r = series_[static_cast<std::size_t>(series)];
  return s.rings_ + r.offset + std::size_t(s.t_ % r.history) * r.channels;
}

namespace {
void prefetch_floats(const float* p, int n) noexcept {
  const char* b = reinterpret_cast<const char*>(p);
  const char* e = reinterpret_cast<const char*>(p + n);
  for (; b < e; b += 64) __builtin_prefetch(b, 0, 3);
  __builtin_prefetch(e - 1, 0, 3);
}
}  // namespace

void StreamingNetwork::prefetch(const State& s) const noexcept {
  for (const Op& op : ops_) {
    const int cin = series_[static_cast<std::size_t>(op.in)].channels;
    const int cout = series_[static_cast<std::size_t>(op.out)].channels;
    const int taps = op.kind == OpKind::kDense ? 1 : op.taps;
    for (int k = 0; k < taps; ++k) prefetch_floats(column(s, op.in, std::int64_t(k) * op.lag), cin);
    prefetch_floats(column(s, op.out, 0), cout);  // the column this push writes
  }
}

bool StreamingNetwork::push(State& s, const float* input, float* probabilities) const noexcept {
  std::copy(input, input + in_channels_, newest(s, 0));
  for (const Op& op : ops_) {
    const int cin = series_[static_cast<std::size_t>(op.in)].channels;
    const int cout = series_[static_cast<std::size_t>(op.out)].channels;
    float* y = newest(s, op.out);
    switch (op.kind) {
      case OpKind::kConv: {
        float* g = s.gather_.data();
        for (int k = 0; k < op.taps; ++k) {
          const float* x = column(s, op.in, std::int64_t(op.taps - 1 - k) * op.lag);
          std::copy(x, x + cin, g + std::size_t(k) * cin);
        }
        const Eigen::Map<const RowMatrix> w(weights_.data() + op.weight, cout, Eigen::Index(op.taps) * cin);
        // y = b, then y += W x: a product inside a sum would be evaluated into a temporary.
        std::copy(weights_.data() + op.bias, weights_.data() + op.bias + cout, y);
        Eigen::Map<Vector>(y, cout).noalias() += w * Eigen::Map<const Vector>(g, Eigen::Index(op.taps) * cin);
        break;
      }
      case OpKind::kDense: {
        const Eigen::Map<const RowMatrix> w(weights_.data() + op.weight, cout, cin);
        std::copy(weights_.data() + op.bias, weights_.data() + op.bias + cout, y);
        Eigen::Map<Vector>(y, cout).noalias() += w * Eigen::Map<const Vector>(column(s, op.in, 0), cin);
        break;
      }
      case OpKind::kAvgPool:
      case OpKind::kMaxPool: {
        std::copy(column(s, op.in, 0), column(s, op.in, 0) + cin, y);
        for (int j = 1; j < op.taps; ++j) {
          const float* x = column(s, op.in, std::int64_t(j) * op.lag);
          if (op.kind == OpKind::kMaxPool) {
            for (int c = 0; c < cin; ++c) y[c] = std::max(y[c], x[c]);
          } else {
            for (int c = 0; c < cin; ++c) y[c] += x[c];
          }
        }
        if (op.kind == OpKind::kAvgPool)
          for (int c = 0; c < cin; ++c) y[c] /= float(op.taps);
        break;
      }
      case OpKind::kReLU:
      case OpKind::kTanh:
      case OpKind::kLastStep: {
        const float* x = column(s, op.in, 0);
        std::copy(x, x + cin, y);
        break;
      }
      case OpKind::kMultiply: {
        const float* x = column(s, op.in, 0);
        for (int c = 0; c < cout; ++c) y[c] = x[c] * x[c + cout];
        break;
      }
    }
    if (op.activation == Activation::kReLU || op.kind == OpKind::kReLU) {
      for (int c = 0; c < cout; ++c) y[c] = std::max(y[c], 0.0f);
    } else if (op.activation == Activation::kTanh || op.kind == OpKind::kTanh) {
      for (int c = 0; c < cout; ++c) y[c] = std::tanh(y[c]);
    }
  }
  const bool ready = s.t_ + 1 >= receptive_field_;
  if (ready) {
    // The members' mean logits, then their softmax (and the rotor heads').
    float* z = probabilities;
    const int n = heads_.outputs();
    const float* z0 = column(s, outputs_.front(), 0);
    std::copy(z0, z0 + n, z);
    for (std::size_t m = 1; m < outputs_.size(); ++m) {
      const float* zm = column(s, outputs_[m], 0);
      for (int k = 0; k < n; ++k) z[k] += zm[k];
    }
    if (outputs_.size() > 1)
      for (int k = 0; k < n; ++k) z[k] /= static_cast<float>(outputs_.size());
    activate(z, heads_, z);
  }
  ++s.t_;
  return ready;
}

}  // namespace rotorguard::cnn
