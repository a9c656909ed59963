// The layers a rotorguard 1D-CNN is made of, as plain data: a NetworkSpec is the
// list of LayerSpec that a model file stores and that code writes with the
// builders below. Between layers a tensor is channels x time, row-major ([c][t]);
// the layers that drop time (GlobalAvgPool, LastStep, Flatten, Dense) give a
// vector, which is a tensor of length 1.
#pragma once

#include <string>
#include <vector>

namespace rotorguard::cnn {

enum class LayerKind {
  kConv1D,         // filters x kernel taps per input channel, dilated, same length as its input
  kMaxPool1D,      // per channel, window `size` every `stride` samples, no padding
  kAvgPool1D,      // as kMaxPool1D, the mean
  kGlobalAvgPool,  // per channel mean over time -> [channels]
  kLastStep,       // the newest time step -> [channels]; the causal summary
  kFlatten,        // [channels][time] -> [channels * time]
  kDense,          // fully connected on the flattened input -> [units]
  kTanh,
  kReLU,
  kMultiply,       // [2C][T] -> [C][T]: channel c times channel c + C; after a linear conv1d, bilinear
                   // features of two filtered inputs (their means over time: cross-spectra)
};

struct LayerSpec {
  LayerKind kind = LayerKind::kDense;
  int filters = 0;     // Conv1D: output channels
  int kernel = 0;      // Conv1D: taps
  int dilation = 1;    // Conv1D: samples between taps
  bool causal = true;  // Conv1D: output t sees inputs <= t (left zero padding); false: centred
  int size = 0;        // pooling: window [samples]
  int stride = 0;      // pooling: step between windows [samples]; 0 = size
  int units = 0;       // Dense: outputs; 0 = the network's class count

  static LayerSpec conv1d(int filters, int kernel, int dilation = 1, bool causal = true);
  static LayerSpec max_pool1d(int size, int stride = 0);
  static LayerSpec avg_pool1d(int size, int stride = 0);
  static LayerSpec global_avg_pool();
  static LayerSpec last_step();
  static LayerSpec flatten();
  static LayerSpec dense(int units = 0);
  static LayerSpec tanh();
  static LayerSpec relu();
  static LayerSpec multiply();

  bool operator==(const LayerSpec& other) const noexcept;
  bool operator!=(const LayerSpec& other) const noexcept { return !(*this == other); }
};

using NetworkSpec = std::vector<LayerSpec>;

// Tensor shape between two layers; a vector has length 1.
struct Shape {
  int channels = 0;
  int length = 0;
  int size() const noexcept { return channels * length; }
};

const char* to_string(LayerKind kind) noexcept;
// "conv1d(16,k5,d2)", "conv1d(8,k3,d1,centred)", "max_pool1d(2,s2)", "dense(21)", "relu".
std::string to_string(const LayerSpec& layer);

}  // namespace rotorguard::cnn
