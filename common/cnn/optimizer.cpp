#include "cnn/optimizer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rotorguard::cnn {

namespace {
OptimizerOptions with_rate(OptimizerOptions::Kind kind, float learning_rate) {
  OptimizerOptions o;
  o.kind = kind;
  o.learning_rate = learning_rate;
  return o;
}
}  // namespace

OptimizerOptions OptimizerOptions::sgd(float learning_rate, float momentum, float weight_decay) {
  OptimizerOptions o = with_rate(Kind::kSgd, learning_rate);
  o.momentum = momentum;
  o.weight_decay = weight_decay;
  return o;
}

OptimizerOptions OptimizerOptions::adam(float learning_rate, float beta1, float beta2, float epsilon) {
  OptimizerOptions o = with_rate(Kind::kAdam, learning_rate);
  o.beta1 = beta1;
  o.beta2 = beta2;
  o.epsilon = epsilon;
  return o;
}

Optimizer::Optimizer(const OptimizerOptions& options, std::size_t parameters)
    : options_(options), first_(parameters, 0.0f), second_(options.kind == OptimizerOptions::Kind::kAdam ? parameters : 0, 0.0f) {
  const auto in_unit = [](float b) { return b >= 0.0f && b < 1.0f; };
  if (!(options.learning_rate > 0.0f)) throw std::invalid_argument("optimizer: learning rate must be > 0");
  if (!in_unit(options.momentum) || !in_unit(options.beta1) || !in_unit(options.beta2))
    throw std::invalid_argument("optimizer: momentum, beta1 and beta2 must be in [0, 1)");
  if (options.weight_decay < 0.0f || options.epsilon < 0.0f)
    throw std::invalid_argument("optimizer: weight decay and epsilon must be >= 0");
}

void Optimizer::step(float* params, const float* grads) noexcept {
  ++steps_;
  const std::size_t n = first_.size();
  const float lr = options_.learning_rate, decay = options_.weight_decay;
  if (options_.kind == OptimizerOptions::Kind::kSgd) {
    const float mu = options_.momentum;
    for (std::size_t i = 0; i < n; ++i) {
      first_[i] = mu * first_[i] + (grads[i] + decay * params[i]);
      params[i] -= lr * first_[i];
    }
    return;
  }
  const float b1 = options_.beta1, b2 = options_.beta2;
  beta1_power_ *= b1;
  beta2_power_ *= b2;
  const float step_size = static_cast<float>(lr / (1.0 - beta1_power_));
  const float rms_correction = static_cast<float>(1.0 / std::sqrt(1.0 - beta2_power_));
  for (std::size_t i = 0; i < n; ++i) {
    const float g = grads[i] + decay * params[i];
    first_[i] = b1 * first_[i] + (1.0f - b1) * g;
    second_[i] = b2 * second_[i] + (1.0f - b2) * g * g;
    params[i] -= step_size * first_[i] / (std::sqrt(second_[i]) * rms_correction + options_.epsilon);
  }
}

void Optimizer::reset() noexcept {
  std::fill(first_.begin(), first_.end(), 0.0f);
  std::fill(second_.begin(), second_.end(), 0.0f);
  beta1_power_ = beta2_power_ = 1.0;
  steps_ = 0;
}

}  // namespace rotorguard::cnn
