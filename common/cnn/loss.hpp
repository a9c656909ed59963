// Softmax cross-entropy on logits, computed from logits - max(logits) so that no
// exp() overflows: CE = log(sum_k exp(z_k - m)) - (z_y - m), dCE/dz = softmax(z) - onehot(y).
#pragma once

#include <algorithm>
#include <cmath>

namespace rotorguard::cnn {

template <typename Scalar>
void softmax(const Scalar* logits, int classes, Scalar* probabilities) noexcept {
  const Scalar top = *std::max_element(logits, logits + classes);
  Scalar sum = 0;
  for (int k = 0; k < classes; ++k) sum += probabilities[k] = std::exp(logits[k] - top);
  for (int k = 0; k < classes; ++k) probabilities[k] /= sum;
}

// -log softmax(logits)[label]. With grad, also writes scale * dCE/dlogits (classes scalars).
template <typename Scalar>
Scalar cross_entropy(const Scalar* logits, int classes, int label, Scalar* grad = nullptr, Scalar scale = 1) noexcept {
  const Scalar top = *std::max_element(logits, logits + classes);
  Scalar sum = 0;
  for (int k = 0; k < classes; ++k) sum += std::exp(logits[k] - top);
  const Scalar log_sum = std::log(sum);
  if (grad != nullptr) {
    for (int k = 0; k < classes; ++k) grad[k] = scale * std::exp(logits[k] - top - log_sum);
    grad[label] -= scale;
  }
  return log_sum - (logits[label] - top);
}

// The loss weight of a sample: its own weight times its class's (a null pointer counts as 1).
template <typename Scalar>
Scalar loss_weight(const Scalar* sample_weights, const Scalar* class_weights, int i, int label) noexcept {
  return (sample_weights != nullptr ? sample_weights[i] : Scalar(1)) *
         (class_weights != nullptr ? class_weights[label] : Scalar(1));
}

// Weighted mean over n samples, sum_i w_i CE_i / sum_i w_i with w_i = loss_weight(); with grad,
// writes its gradient (n x classes). 0 (and a zero gradient) when every weight is 0.
template <typename Scalar>
Scalar weighted_cross_entropy(const Scalar* logits, int n, int classes, const int* labels,
                              const Scalar* sample_weights, const Scalar* class_weights, Scalar* grad) noexcept {
  Scalar total = 0;
  for (int i = 0; i < n; ++i) total += loss_weight(sample_weights, class_weights, i, labels[i]);
  Scalar loss = 0;
  for (int i = 0; i < n; ++i) {
    const Scalar w = total > 0 ? loss_weight(sample_weights, class_weights, i, labels[i]) / total : Scalar(0);
    loss += w * cross_entropy(logits + i * classes, classes, labels[i], grad != nullptr ? grad + i * classes : nullptr, w);
  }
  return loss;
}

}  // namespace rotorguard::cnn
