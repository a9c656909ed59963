// Streaming inference: the live path feeds a network one input column (one IMU
// sample's channels) at a time, and each causal layer computes only its newest
// output column from the history it keeps, instead of the whole window.
//
// Every time series between two layers keeps a ring of its newest columns, as
// many as the next layer looks back. A series has a period P in input samples:
// 1 at the input, P x stride after a pool. A causal conv1d of kernel k and
// dilation d on it reads the columns P*d*j samples back (j = 0 .. k-1), a pool
// of size z the columns P*j back (j = 0 .. z-1); both write one column per
// input sample. A pool therefore costs nothing per sample beyond its window,
// and the layers after it run one column per sample: the full-window pass
// evaluates the same columns, one pool phase per window end.
//
// Exactly equal to BasicNetwork::predict on the window that ends at the newest
// sample (up to the order of float sums) when:
//  - the time axis ends in last_step: global_avg_pool and flatten depend on where
//    the window starts (a causal conv pads the window's start with zeros), and
//    are refused;
//  - every conv1d is causal: a centred one reads ahead;
//  - the receptive field (the samples the newest output depends on) fits the
//    window, so that the window's padding never reaches the output;
//  - each pool's windows end at its input's newest column ((length - size) is a
//    multiple of stride), so that the full-window pass does not drop the newest
//    samples.
// Construction checks all of it and names the layer that breaks it.
//
// An ensemble (several networks on the same input) streams as one: each member
// keeps its own series, and the output is the softmax of the members' mean
// logits.
//
// push() allocates nothing, takes no lock and is noexcept: one State per stream
// (vehicle), any number of States per StreamingNetwork, one thread per State.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "cnn/aligned.hpp"
#include "cnn/heads.hpp"
#include "cnn/network.hpp"

namespace rotorguard::cnn {

class StreamingNetwork {
 public:
  // One stream's history: the rings of every series and a gather buffer.
  class State {
   public:
    State() = default;
    State(State&&) noexcept = default;
    State& operator=(State&&) noexcept = default;
    State(const State&) = delete;  // rings_ may point into own_
    State& operator=(const State&) = delete;
    // Input columns pushed since the last reset.
    std::int64_t samples() const noexcept { return t_; }

   private:
    friend class StreamingNetwork;
    float* rings_ = nullptr;    // ring_floats() floats: own_'s, or the caller's storage
    AlignedVector<float> own_;
    AlignedVector<float> gather_;
    std::int64_t t_ = 0;
  };

  // Copies the weights (rearranged for one column at a time). Throws
  // std::invalid_argument, naming the layer, when the network cannot stream
  // exactly (see above). rotor_heads: the network's last outputs are that
  // many rotors' heads (cnn/heads.hpp; 0 or kMaxRotorHeads).
  explicit StreamingNetwork(const Network& net, int rotor_heads = 0);
  // An ensemble: every member must read the same input channels and window and
  // give the same outputs, and each must stream exactly.
  explicit StreamingNetwork(const std::vector<const Network*>& members, int rotor_heads = 0);

  int in_channels() const noexcept { return in_channels_; }
  // The classes' softmax; outputs() counts the rotor heads' values after them.
  int classes() const noexcept { return classes_; }
  int outputs() const noexcept { return heads_.outputs(); }
  const Heads& heads() const noexcept { return heads_; }
  int window() const noexcept { return window_; }
  // Input samples the newest output depends on (<= window()).
  int receptive_field() const noexcept { return receptive_field_; }
  // Networks it runs (1, or an ensemble's members).
  int members() const noexcept { return static_cast<int>(outputs_.size()); }
  // Multiply-adds per pushed sample (conv1d and dense).
  std::int64_t multiply_adds_per_sample() const noexcept { return multiply_adds_; }
  // Floats one State holds.
  std::size_t state_floats() const noexcept { return ring_floats_ + gather_floats_; }

  [[nodiscard]] State make_state() const;
  // The same, its rings in the caller's `storage` of ring_floats() floats,
  // 64-byte aligned, which must outlive the state (one arena for many
  // streams: see inference::Engine).
  [[nodiscard]] State make_state(float* storage) const;
  std::size_t ring_floats() const noexcept { return ring_floats_; }
  // Forgets the history: the next receptive_field() pushes warm the stream up again.
  void reset(State& s) const noexcept;
  // One input column (in_channels() scalars, normalised as the model's windows).
  // Writes the outputs() values (the class probabilities, then the rotor
  // heads': cnn::activate) and returns true once
  // receptive_field() columns have been pushed since the reset; before that it
  // returns false and leaves `probabilities` alone.
  bool push(State& s, const float* column, float* probabilities) const noexcept;
  // Asks the CPU to bring into cache the columns the next push(s) reads and
  // writes, and nothing else: a caller with many streams calls it for the next
  // stream while it pushes the current one, so that the next push does not wait
  // on memory (a fleet's states do not fit in the caches).
  void prefetch(const State& s) const noexcept;

 private:
  enum class OpKind { kConv, kAvgPool, kMaxPool, kReLU, kTanh, kMultiply, kLastStep, kDense };
  enum class Activation { kNone, kReLU, kTanh };  // fused into the conv1d or dense before it
  struct Series {
    int channels = 0;
    int history = 1;         // columns kept (the consumer's largest lag + 1)
    std::size_t offset = 0;  // first float of its ring in State::rings_
  };
  struct Op {
    OpKind kind;
    int in = 0, out = 0;           // series indices
    int taps = 1;                  // conv1d: kernel; pools: size
    int lag = 0;                   // samples between two taps
    std::size_t weight = 0, bias = 0;  // offsets into weights_ (conv1d and dense)
    Activation activation = Activation::kNone;
  };

  void add_member(const Network& net, std::vector<float>& weights);
  const float* column(const State& s, int series, std::int64_t lag) const noexcept;
  float* newest(State& s, int series) const noexcept;

  int in_channels_ = 0, classes_ = 0, window_ = 0, receptive_field_ = 1;
  Heads heads_;
  std::int64_t multiply_adds_ = 0;
  std::vector<Series> series_;
  std::vector<int> outputs_;  // each member's logits series
  std::vector<Op> ops_;
  AlignedVector<float> weights_;
  std::size_t ring_floats_ = 0, gather_floats_ = 0;
};

}  // namespace rotorguard::cnn
