// First-order optimisers on a flat parameter vector (Network::parameter_data()).
//   SGD:  v = momentum * v + (g + weight_decay * w);  w -= lr * v
//   Adam: g' = g + weight_decay * w;  m = b1 m + (1 - b1) g';  v = b2 v + (1 - b2) g'^2;
//         w -= lr / (1 - b1^t) * m / (sqrt(v) / sqrt(1 - b2^t) + eps)   (Kingma & Ba 2015, Alg. 1,
//         with eps outside the bias correction as PyTorch does)
// Weight decay is the coupled L2 form and applies to every parameter, biases too.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace rotorguard::cnn {

struct OptimizerOptions {
  enum class Kind { kSgd, kAdam };
  Kind kind = Kind::kAdam;
  float learning_rate = 1e-3f;
  float momentum = 0.9f;      // SGD; 0 = plain gradient descent
  float weight_decay = 0.0f;  // L2 coefficient added to the gradient
  float beta1 = 0.9f;         // Adam: first-moment decay
  float beta2 = 0.999f;       // Adam: second-moment decay
  float epsilon = 1e-8f;      // Adam: added to the RMS

  static OptimizerOptions sgd(float learning_rate, float momentum = 0.9f, float weight_decay = 0.0f);
  static OptimizerOptions adam(float learning_rate, float beta1 = 0.9f, float beta2 = 0.999f, float epsilon = 1e-8f);
};

class Optimizer {
 public:
  // Throws std::invalid_argument on a learning rate <= 0 or a decay outside [0, 1).
  Optimizer(const OptimizerOptions& options, std::size_t parameters);

  // One update of `parameters` scalars from their gradient.
  void step(float* params, const float* grads) noexcept;
  void set_learning_rate(float learning_rate) noexcept { options_.learning_rate = learning_rate; }
  const OptimizerOptions& options() const noexcept { return options_; }
  std::int64_t steps() const noexcept { return steps_; }
  // Forgets the moments and the step count.
  void reset() noexcept;

 private:
  OptimizerOptions options_;
  std::vector<float> first_, second_;  // SGD velocity / Adam m; Adam v
  double beta1_power_ = 1.0, beta2_power_ = 1.0;  // b^t by multiplication: no pow() differences between libms
  std::int64_t steps_ = 0;
};

}  // namespace rotorguard::cnn
