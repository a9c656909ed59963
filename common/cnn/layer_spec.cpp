#include "cnn/layer_spec.hpp"

namespace rotorguard::cnn {

namespace {
LayerSpec pool(LayerKind kind, int size, int stride) {
  LayerSpec s;
  s.kind = kind;
  s.size = size;
  s.stride = stride > 0 ? stride : size;
  return s;
}
LayerSpec plain(LayerKind kind) {
  LayerSpec s;
  s.kind = kind;
  return s;
}
}  // namespace

LayerSpec LayerSpec::conv1d(int filters, int kernel, int dilation, bool causal) {
  LayerSpec s = plain(LayerKind::kConv1D);
  s.filters = filters;
  s.kernel = kernel;
  s.dilation = dilation;
  s.causal = causal;
  return s;
}

LayerSpec LayerSpec::max_pool1d(int size, int stride) { return pool(LayerKind::kMaxPool1D, size, stride); }
LayerSpec LayerSpec::avg_pool1d(int size, int stride) { return pool(LayerKind::kAvgPool1D, size, stride); }
LayerSpec LayerSpec::global_avg_pool() { return plain(LayerKind::kGlobalAvgPool); }
LayerSpec LayerSpec::last_step() { return plain(LayerKind::kLastStep); }
LayerSpec LayerSpec::flatten() { return plain(LayerKind::kFlatten); }
LayerSpec LayerSpec::tanh() { return plain(LayerKind::kTanh); }
LayerSpec LayerSpec::relu() { return plain(LayerKind::kReLU); }
LayerSpec LayerSpec::multiply() { return plain(LayerKind::kMultiply); }

LayerSpec LayerSpec::dense(int units) {
  LayerSpec s = plain(LayerKind::kDense);
  s.units = units;
  return s;
}

bool LayerSpec::operator==(const LayerSpec& o) const noexcept {
  return kind == o.kind && filters == o.filters && kernel == o.kernel && dilation == o.dilation &&
         causal == o.causal && size == o.size && stride == o.stride && units == o.units;
}

const char* to_string(LayerKind kind) noexcept {
  switch (kind) {
    case LayerKind::kConv1D: return "conv1d";
    case LayerKind::kMaxPool1D: return "max_pool1d";
    case LayerKind::kAvgPool1D: return "avg_pool1d";
    case LayerKind::kGlobalAvgPool: return "global_avg_pool";
    case LayerKind::kLastStep: return "last_step";
    case LayerKind::kFlatten: return "flatten";
    case LayerKind::kDense: return "dense";
    case LayerKind::kTanh: return "tanh";
    case LayerKind::kReLU: return "relu";
    case LayerKind::kMultiply: return "multiply";
  }
  return "?";
}

std::string to_string(const LayerSpec& s) {
  std::string out = to_string(s.kind);
  switch (s.kind) {
    case LayerKind::kConv1D:
      out += "(" + std::to_string(s.filters) + ",k" + std::to_string(s.kernel) + ",d" +
             std::to_string(s.dilation) + (s.causal ? ")" : ",centred)");
      break;
    case LayerKind::kMaxPool1D:
    case LayerKind::kAvgPool1D:
      out += "(" + std::to_string(s.size) + ",s" + std::to_string(s.stride > 0 ? s.stride : s.size) + ")";
      break;
    case LayerKind::kDense:
      out += "(" + (s.units > 0 ? std::to_string(s.units) : std::string("classes")) + ")";
      break;
    default:
      break;
  }
  return out;
}

}  // namespace rotorguard::cnn
