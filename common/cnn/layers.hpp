// The layer kernels behind BasicNetwork (internal to the cnn library). A layer
// is immutable after construction: it knows its shapes and where its parameters
// sit in the network's flat parameter vector, and works on caller-owned buffers,
// so one layer object serves any number of threads and network copies.
//
// Buffers hold n samples, each padded_stride(shape.size()) scalars apart
// ([sample][channel][time]); parameters and gradients are the layer's own slice.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "cnn/aligned.hpp"
#include "cnn/layer_spec.hpp"
#include "cnn/network.hpp"

namespace rotorguard::cnn {

template <typename Scalar>
struct BackwardArgs {
  const Scalar* params;      // this layer's parameters
  const Scalar* in;          // n inputs, as forward saw them
  const Scalar* out;         // n outputs forward wrote
  const Scalar* grad_out;    // dLoss/dout, n samples
  Scalar* grad_in;           // dLoss/din, overwritten; nullptr when nobody needs it
  Scalar* grad_params;       // this layer's gradient slice, accumulated (+=)
  int n;
  Scalar* scratch;           // scratch_size() scalars
};

template <typename Scalar>
class Layer {
 public:
  Layer(Shape in, Shape out) : in_(in), out_(out) {}
  virtual ~Layer() = default;

  Shape in_shape() const noexcept { return in_; }
  Shape out_shape() const noexcept { return out_; }
  int in_stride() const noexcept { return padded_stride(in_.size()); }
  int out_stride() const noexcept { return padded_stride(out_.size()); }

  virtual std::size_t parameter_count() const noexcept { return 0; }
  // Tensors of this layer, offsets relative to its slice; named "<prefix>.weight", "<prefix>.bias".
  virtual std::vector<ParamInfo> parameter_info(const std::string& prefix) const { return {}; }
  // Weights from the draw, biases 0. feeds_relu selects He over Glorot scaling.
  virtual void initialise(Scalar* params, std::mt19937_64& rng, bool feeds_relu) const {}
  virtual std::size_t scratch_size() const noexcept { return 0; }
  virtual std::int64_t multiply_adds() const noexcept { return 0; }

  virtual void forward(const Scalar* params, const Scalar* in, Scalar* out, int n, Scalar* scratch) const noexcept = 0;
  virtual void backward(const BackwardArgs<Scalar>& a) const noexcept = 0;

 private:
  Shape in_, out_;
};

// Throws std::invalid_argument when the layer does not fit its input (the message
// names the layer); a Dense with units 0 gets `classes` outputs.
template <typename Scalar>
std::unique_ptr<Layer<Scalar>> make_layer(const LayerSpec& spec, Shape in, int classes);

}  // namespace rotorguard::cnn
