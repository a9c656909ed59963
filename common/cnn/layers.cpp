#include "cnn/layers.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "cnn/random.hpp"

namespace rotorguard::cnn {
namespace {

using Eigen::Index;
template <typename S>
using RowMatrix = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
template <typename S>
using MatrixMap = Eigen::Map<RowMatrix<S>, 0, Eigen::OuterStride<>>;
template <typename S>
using ConstMatrixMap = Eigen::Map<const RowMatrix<S>, 0, Eigen::OuterStride<>>;
template <typename S>
using VectorMap = Eigen::Map<Eigen::Matrix<S, Eigen::Dynamic, 1>>;
template <typename S>
using ConstVectorMap = Eigen::Map<const Eigen::Matrix<S, Eigen::Dynamic, 1>>;

// Row-major rows x cols at p, `stride` scalars from one row to the next.
template <typename S>
MatrixMap<S> matrix(S* p, Index rows, Index cols, Index stride) {
  return MatrixMap<S>(p, rows, cols, Eigen::OuterStride<>(stride));
}
template <typename S>
ConstMatrixMap<S> matrix(const S* p, Index rows, Index cols, Index stride) {
  return ConstMatrixMap<S>(p, rows, cols, Eigen::OuterStride<>(stride));
}

// The largest GEMM depth whose packed panels Eigen keeps on the stack for a one-row tile.
template <typename S>
constexpr Index kStackDepth = Index(EIGEN_STACK_ALLOCATION_LIMIT / sizeof(S));

// dst += lhs * rhs. Eigen packs panels of kc x mc and kc x nc scalars (kc <= depth)
// on the stack up to EIGEN_STACK_ALLOCATION_LIMIT and on the heap above it; tiling
// rows and columns to depth x tile <= that limit keeps every product allocation-free.
template <typename Dst, typename Lhs, typename Rhs>
void multiply_add(Dst dst, const Lhs& lhs, const Rhs& rhs) noexcept {
  using S = typename Dst::Scalar;
  const Index tile = std::max<Index>(1, kStackDepth<S> / std::max<Index>(1, lhs.cols()));
  for (Index i = 0; i < dst.rows(); i += tile) {
    const Index rows = std::min(tile, dst.rows() - i);
    for (Index j = 0; j < dst.cols(); j += tile) {
      const Index cols = std::min(tile, dst.cols() - j);
      dst.block(i, j, rows, cols).noalias() += lhs.middleRows(i, rows) * rhs.middleCols(j, cols);
    }
  }
}

double init_limit(int fan_in, int fan_out, bool feeds_relu) {
  return feeds_relu ? std::sqrt(6.0 / fan_in) : std::sqrt(6.0 / (fan_in + fan_out));
}

template <typename S>
void fill_uniform(S* p, std::size_t n, double limit, std::mt19937_64& rng) {
  for (std::size_t i = 0; i < n; ++i) p[i] = static_cast<S>((2.0 * uniform01(rng) - 1.0) * limit);
}

// Filters x (in_channels * kernel) weights, then the biases, as im2col + GEMM:
// row (c, k) of the column matrix is input channel c shifted so that column t
// holds x[c][t + k * dilation - pad] (0 outside the window). Causal: pad =
// (kernel - 1) * dilation, so tap kernel-1 is the current sample and nothing
// reads ahead of t.
template <typename S>
class Conv1D final : public Layer<S> {
 public:
  Conv1D(const LayerSpec& s, Shape in)
      : Layer<S>(in, {s.filters, in.length}),
        filters_(s.filters),
        kernel_(s.kernel),
        dilation_(s.dilation),
        pad_(s.causal ? (s.kernel - 1) * s.dilation : (s.kernel - 1) * s.dilation / 2),
        depth_(in.channels * s.kernel) {}

  std::size_t parameter_count() const noexcept override { return weight_count() + filters_; }
  std::vector<ParamInfo> parameter_info(const std::string& prefix) const override {
    return {{prefix + ".weight", {filters_, this->in_shape().channels, kernel_}, 0, weight_count()},
            {prefix + ".bias", {filters_}, weight_count(), std::size_t(filters_)}};
  }
  void initialise(S* params, std::mt19937_64& rng, bool feeds_relu) const override {
    fill_uniform(params, weight_count(), init_limit(depth_, filters_ * kernel_, feeds_relu), rng);
    std::fill(params + weight_count(), params + parameter_count(), S(0));
  }
  std::size_t scratch_size() const noexcept override { return 2 * std::size_t(depth_) * length(); }
  std::int64_t multiply_adds() const noexcept override { return std::int64_t(filters_) * depth_ * length(); }

  void forward(const S* params, const S* in, S* out, int n, S* scratch) const noexcept override {
    const int t_len = length();
    const auto w = matrix(params, filters_, depth_, depth_);
    const S* bias = params + weight_count();
    for (int s = 0; s < n; ++s) {
      im2col(in + std::size_t(s) * this->in_stride(), scratch);
      S* y = out + std::size_t(s) * this->out_stride();
      for (int f = 0; f < filters_; ++f) std::fill(y + f * t_len, y + (f + 1) * t_len, bias[f]);
      multiply_add(matrix(y, filters_, t_len, t_len), w, matrix<S>(scratch, depth_, t_len, t_len));
    }
  }

  void backward(const BackwardArgs<S>& a) const noexcept override {
    const int t_len = length();
    const auto w = matrix(a.params, filters_, depth_, depth_);
    const auto grad_w = matrix(a.grad_params, filters_, depth_, depth_);
    S* grad_bias = a.grad_params + weight_count();
    S* cols = a.scratch;
    S* grad_cols = a.scratch + std::size_t(depth_) * t_len;
    for (int s = 0; s < a.n; ++s) {
      const S* gy = a.grad_out + std::size_t(s) * this->out_stride();
      const auto grad_y = matrix(gy, filters_, t_len, t_len);
      im2col(a.in + std::size_t(s) * this->in_stride(), cols);
      multiply_add(grad_w, grad_y, matrix<S>(cols, depth_, t_len, t_len).transpose());
      for (int f = 0; f < filters_; ++f) {
        S sum = 0;
        for (int t = 0; t < t_len; ++t) sum += gy[f * t_len + t];
        grad_bias[f] += sum;
      }
      if (a.grad_in == nullptr) continue;
      std::fill(grad_cols, grad_cols + std::size_t(depth_) * t_len, S(0));
      multiply_add(matrix(grad_cols, depth_, t_len, t_len), w.transpose(), grad_y);
      col2im(grad_cols, a.grad_in + std::size_t(s) * this->in_stride());
    }
  }

 private:
  std::size_t weight_count() const noexcept { return std::size_t(filters_) * depth_; }
  int length() const noexcept { return this->in_shape().length; }

  // Calls row(c, k, shift, lo, hi) for every column row: column t reads input t + shift, valid for t in [lo, hi).
  template <typename Fn>
  void for_each_row(Fn&& row) const noexcept {
    const int t_len = length();
    for (int c = 0; c < this->in_shape().channels; ++c) {
      for (int k = 0; k < kernel_; ++k) {
        const int shift = k * dilation_ - pad_;
        const int lo = std::clamp(-shift, 0, t_len);
        row(c, k, shift, lo, std::max(lo, std::clamp(t_len - shift, 0, t_len)));
      }
    }
  }

  void im2col(const S* x, S* cols) const noexcept {
    const int t_len = length();
    for_each_row([&](int c, int k, int shift, int lo, int hi) {
      S* dst = cols + (std::size_t(c) * kernel_ + k) * t_len;
      const S* src = x + std::size_t(c) * t_len;
      std::fill(dst, dst + lo, S(0));
      if (hi > lo) std::copy(src + (lo + shift), src + (hi + shift), dst + lo);
      std::fill(dst + hi, dst + t_len, S(0));
    });
  }

  void col2im(const S* grad_cols, S* grad_x) const noexcept {
    const int t_len = length();
    std::fill(grad_x, grad_x + this->in_shape().size(), S(0));
    for_each_row([&](int c, int k, int shift, int lo, int hi) {
      const S* src = grad_cols + (std::size_t(c) * kernel_ + k) * t_len;
      S* dst = grad_x + std::size_t(c) * t_len;
      for (int t = lo; t < hi; ++t) dst[t + shift] += src[t];
    });
  }

  int filters_, kernel_, dilation_, pad_, depth_;
};

// Max or mean over windows of `size` samples every `stride`, per channel, no padding.
// Max: the gradient goes to the first maximum of the window.
template <typename S>
class Pool1D final : public Layer<S> {
 public:
  Pool1D(const LayerSpec& s, Shape in, int stride, bool is_max)
      : Layer<S>(in, {in.channels, (in.length - s.size) / stride + 1}), size_(s.size), stride_(stride), max_(is_max) {}

  void forward(const S* params, const S* in, S* out, int n, S* scratch) const noexcept override {
    for_each_window(n, [&](std::size_t in_at, std::size_t out_at) {
      const S* x = in + in_at;
      if (max_) {
        out[out_at] = x[argmax(x)];
      } else {
        S sum = 0;
        for (int i = 0; i < size_; ++i) sum += x[i];
        out[out_at] = sum / S(size_);
      }
    });
  }

  void backward(const BackwardArgs<S>& a) const noexcept override {
    if (a.grad_in == nullptr) return;
    for (int s = 0; s < a.n; ++s) {
      S* g = a.grad_in + std::size_t(s) * this->in_stride();
      std::fill(g, g + this->in_shape().size(), S(0));
    }
    for_each_window(a.n, [&](std::size_t in_at, std::size_t out_at) {
      const S g = a.grad_out[out_at];
      if (max_) {
        a.grad_in[in_at + argmax(a.in + in_at)] += g;
      } else {
        for (int i = 0; i < size_; ++i) a.grad_in[in_at + i] += g / S(size_);
      }
    });
  }

 private:
  int argmax(const S* x) const noexcept {
    int best = 0;
    for (int i = 1; i < size_; ++i)
      if (x[i] > x[best]) best = i;
    return best;
  }
  // fn(input offset of the window, output offset) for every window of n samples.
  template <typename Fn>
  void for_each_window(int n, Fn&& fn) const noexcept {
    const Shape in = this->in_shape(), out = this->out_shape();
    for (int s = 0; s < n; ++s)
      for (int c = 0; c < in.channels; ++c)
        for (int j = 0; j < out.length; ++j)
          fn(std::size_t(s) * this->in_stride() + std::size_t(c) * in.length + std::size_t(j) * stride_,
             std::size_t(s) * this->out_stride() + std::size_t(c) * out.length + j);
  }

  int size_, stride_;
  bool max_;
};

// Time -> one value per channel: the mean (GlobalAvgPool) or the newest sample (LastStep).
template <typename S>
class TimeReduce final : public Layer<S> {
 public:
  TimeReduce(Shape in, bool last_step) : Layer<S>(in, {in.channels, 1}), last_(last_step) {}

  void forward(const S* params, const S* in, S* out, int n, S* scratch) const noexcept override {
    const int t_len = this->in_shape().length;
    for_each_channel(n, [&](std::size_t in_at, std::size_t out_at) {
      const S* x = in + in_at;
      if (last_) {
        out[out_at] = x[t_len - 1];
        return;
      }
      S sum = 0;
      for (int t = 0; t < t_len; ++t) sum += x[t];
      out[out_at] = sum / S(t_len);
    });
  }

  void backward(const BackwardArgs<S>& a) const noexcept override {
    if (a.grad_in == nullptr) return;
    const int t_len = this->in_shape().length;
    for_each_channel(a.n, [&](std::size_t in_at, std::size_t out_at) {
      S* g = a.grad_in + in_at;
      const S gy = a.grad_out[out_at];
      if (last_) {
        std::fill(g, g + t_len - 1, S(0));
        g[t_len - 1] = gy;
      } else {
        std::fill(g, g + t_len, gy / S(t_len));
      }
    });
  }

 private:
  template <typename Fn>
  void for_each_channel(int n, Fn&& fn) const noexcept {
    for (int s = 0; s < n; ++s)
      for (int c = 0; c < this->in_shape().channels; ++c)
        fn(std::size_t(s) * this->in_stride() + std::size_t(c) * this->in_shape().length,
           std::size_t(s) * this->out_stride() + c);
  }

  bool last_;
};

// Flatten and the activations: one value out per value in.
template <typename S>
class Elementwise final : public Layer<S> {
 public:
  Elementwise(Shape in, Shape out, LayerKind kind) : Layer<S>(in, out), kind_(kind) {}

  void forward(const S* params, const S* in, S* out, int n, S* scratch) const noexcept override {
    const int size = this->in_shape().size();
    for (int s = 0; s < n; ++s) {
      const S* x = in + std::size_t(s) * this->in_stride();
      S* y = out + std::size_t(s) * this->out_stride();
      switch (kind_) {
        case LayerKind::kReLU:
          for (int i = 0; i < size; ++i) y[i] = x[i] > S(0) ? x[i] : S(0);
          break;
        case LayerKind::kTanh:
          for (int i = 0; i < size; ++i) y[i] = std::tanh(x[i]);
          break;
        default:
          std::copy(x, x + size, y);
      }
    }
  }

  void backward(const BackwardArgs<S>& a) const noexcept override {
    if (a.grad_in == nullptr) return;
    const int size = this->in_shape().size();
    for (int s = 0; s < a.n; ++s) {
      const S* y = a.out + std::size_t(s) * this->out_stride();
      const S* gy = a.grad_out + std::size_t(s) * this->out_stride();
      S* gx = a.grad_in + std::size_t(s) * this->in_stride();
      switch (kind_) {
        case LayerKind::kReLU:
          for (int i = 0; i < size; ++i) {
            const S g = gy[i];  // loaded unconditionally, so that the select vectorises
            gx[i] = y[i] > S(0) ? g : S(0);
          }
          break;
        case LayerKind::kTanh:
          for (int i = 0; i < size; ++i) gx[i] = gy[i] * (S(1) - y[i] * y[i]);
          break;
        default:
          std::copy(gy, gy + size, gx);
      }
    }
  }

 private:
  LayerKind kind_;
};

// Channel c of the first half times channel c of the second: y[c][t] = x[c][t] x[C + c][t].
template <typename S>
class Multiply final : public Layer<S> {
 public:
  explicit Multiply(Shape in) : Layer<S>(in, {in.channels / 2, in.length}) {}

  void forward(const S* params, const S* in, S* out, int n, S* scratch) const noexcept override {
    const int half = this->out_shape().size();
    for (int s = 0; s < n; ++s) {
      const S* a = in + std::size_t(s) * this->in_stride();
      const S* b = a + half;
      S* y = out + std::size_t(s) * this->out_stride();
      for (int i = 0; i < half; ++i) y[i] = a[i] * b[i];
    }
  }

  void backward(const BackwardArgs<S>& a) const noexcept override {
    if (a.grad_in == nullptr) return;
    const int half = this->out_shape().size();
    for (int s = 0; s < a.n; ++s) {
      const S* xa = a.in + std::size_t(s) * this->in_stride();
      const S* xb = xa + half;
      const S* gy = a.grad_out + std::size_t(s) * this->out_stride();
      S* ga = a.grad_in + std::size_t(s) * this->in_stride();
      S* gb = ga + half;
      for (int i = 0; i < half; ++i) {
        ga[i] = gy[i] * xb[i];
        gb[i] = gy[i] * xa[i];
      }
    }
  }
};

// units x inputs weights on the flattened input, then the biases. Forward is one
// matrix-vector product per sample (so a sample's logits do not depend on its
// batch); backward is one GEMM per batch.
template <typename S>
class Dense final : public Layer<S> {
 public:
  Dense(Shape in, int units) : Layer<S>(in, {units, 1}), units_(units), inputs_(in.size()) {}

  std::size_t parameter_count() const noexcept override { return weight_count() + units_; }
  std::vector<ParamInfo> parameter_info(const std::string& prefix) const override {
    return {{prefix + ".weight", {units_, inputs_}, 0, weight_count()},
            {prefix + ".bias", {units_}, weight_count(), std::size_t(units_)}};
  }
  void initialise(S* params, std::mt19937_64& rng, bool feeds_relu) const override {
    fill_uniform(params, weight_count(), init_limit(inputs_, units_, feeds_relu), rng);
    std::fill(params + weight_count(), params + parameter_count(), S(0));
  }
  std::int64_t multiply_adds() const noexcept override { return std::int64_t(units_) * inputs_; }

  void forward(const S* params, const S* in, S* out, int n, S* scratch) const noexcept override {
    const auto w = matrix(params, units_, inputs_, inputs_);
    const ConstVectorMap<S> bias(params + weight_count(), units_);
    for (int s = 0; s < n; ++s) {
      VectorMap<S> y(out + std::size_t(s) * this->out_stride(), units_);
      y.noalias() = w * ConstVectorMap<S>(in + std::size_t(s) * this->in_stride(), inputs_);
      y += bias;
    }
  }

  void backward(const BackwardArgs<S>& a) const noexcept override {
    const auto grad_y = matrix(a.grad_out, a.n, units_, this->out_stride());
    multiply_add(matrix(a.grad_params, units_, inputs_, inputs_), grad_y.transpose(),
                 matrix(a.in, a.n, inputs_, this->in_stride()));
    S* grad_bias = a.grad_params + weight_count();
    for (int s = 0; s < a.n; ++s)
      for (int u = 0; u < units_; ++u) grad_bias[u] += grad_y(s, u);
    if (a.grad_in == nullptr) return;
    auto grad_x = matrix(a.grad_in, a.n, inputs_, this->in_stride());
    grad_x.setZero();
    multiply_add(grad_x, grad_y, matrix(a.params, units_, inputs_, inputs_));
  }

 private:
  std::size_t weight_count() const noexcept { return std::size_t(units_) * inputs_; }
  int units_, inputs_;
};

}  // namespace

template <typename S>
std::unique_ptr<Layer<S>> make_layer(const LayerSpec& spec, Shape in, int classes) {
  const auto fail = [&](const std::string& why) {
    throw std::invalid_argument(to_string(spec) + " on input " + std::to_string(in.channels) + " x " +
                                std::to_string(in.length) + ": " + why);
  };
  if (in.size() < 1) fail("empty input");
  switch (spec.kind) {
    case LayerKind::kConv1D:
      if (spec.filters < 1 || spec.kernel < 1 || spec.dilation < 1) fail("filters, kernel and dilation must be >= 1");
      if (in.channels * spec.kernel > kStackDepth<S>) fail("in_channels * kernel too large");
      return std::make_unique<Conv1D<S>>(spec, in);
    case LayerKind::kMaxPool1D:
    case LayerKind::kAvgPool1D: {
      const int stride = spec.stride > 0 ? spec.stride : spec.size;
      if (spec.size < 1) fail("size must be >= 1");
      if (spec.size > in.length) fail("window longer than the input");
      return std::make_unique<Pool1D<S>>(spec, in, stride, spec.kind == LayerKind::kMaxPool1D);
    }
    case LayerKind::kGlobalAvgPool:
    case LayerKind::kLastStep:
      return std::make_unique<TimeReduce<S>>(in, spec.kind == LayerKind::kLastStep);
    case LayerKind::kFlatten:
      return std::make_unique<Elementwise<S>>(in, Shape{in.size(), 1}, spec.kind);
    case LayerKind::kTanh:
    case LayerKind::kReLU:
      return std::make_unique<Elementwise<S>>(in, in, spec.kind);
    case LayerKind::kMultiply:
      if (in.channels % 2 != 0) fail("needs an even channel count (two halves to multiply)");
      return std::make_unique<Multiply<S>>(in);
    case LayerKind::kDense: {
      const int units = spec.units > 0 ? spec.units : classes;
      if (units < 1) fail("units must be >= 1");
      return std::make_unique<Dense<S>>(in, units);
    }
  }
  fail("unknown layer kind");
  return nullptr;
}

template std::unique_ptr<Layer<float>> make_layer<float>(const LayerSpec&, Shape, int);
template std::unique_ptr<Layer<double>> make_layer<double>(const LayerSpec&, Shape, int);

}  // namespace rotorguard::cnn
