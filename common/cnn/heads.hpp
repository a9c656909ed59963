// A network's outputs read as heads: first `classes` logits of one softmax
// (the 21 labels or the 6 conditions), then, with per-rotor heads, for each of
// `rotors` rotors the six logits of its own condition (hover/nominal,
// stabilize, abrupt, destabilize, loss signal, failure: a softmax each) and,
// after all of those, one logit per rotor of its remaining effectiveness
// (a sigmoid: the share of nominal thrust it still gives, 0-1).
//
//   [0, classes)                         the classes' logits
//   classes + 6 r + c                    rotor r's condition c (r = 0 .. rotors-1)
//   classes + 6 rotors + r               rotor r's effectiveness
//
// Per-rotor heads say what the 21 labels cannot: two faulty rotors at once,
// and how much thrust each still has. They share every layer but the last
// dense with the classes, so they cost rotors x 7 more outputs of it.
//
// Loss of one sample (the trainer's): the classes' cross-entropy, plus
// condition_weight x the mean over the rotors of each rotor's condition
// cross-entropy, plus effectiveness_weight x the mean over the rotors of the
// binary cross-entropy of sigmoid(z) against the true effectiveness e (a soft
// target: its gradient is sigmoid(z) - e, its minimum at sigmoid(z) = e).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include "cnn/loss.hpp"

namespace rotorguard::cnn {

inline constexpr int kRotorConditions = 6;
inline constexpr int kMaxRotorHeads = 4;

// One sample's per-rotor truth: each rotor's condition (0-5) and its remaining
// effectiveness as a byte (round(e x 255)).
struct RotorTruth {
  std::array<std::uint8_t, kMaxRotorHeads> condition{};
  std::array<std::uint8_t, kMaxRotorHeads> effectiveness{255, 255, 255, 255};
  // A value that is not finite (unknown) counts as nominal.
  static std::uint8_t quantise(double e) noexcept {
    if (!std::isfinite(e)) return 255;
    const double c = e < 0 ? 0.0 : e > 1 ? 1.0 : e;
    return static_cast<std::uint8_t>(std::lround(c * 255.0));
  }
  float effectiveness_of(int r) const noexcept { return float(effectiveness[std::size_t(r)]) / 255.0f; }
};

struct Heads {
  int classes = 0;
  int rotors = 0;  // 0: no per-rotor heads; else kMaxRotorHeads
  float condition_weight = 1.0f, effectiveness_weight = 1.0f;  // the loss's (above)

  int outputs() const noexcept { return classes + rotors * (kRotorConditions + 1); }
  int rotor_condition(int r) const noexcept { return classes + kRotorConditions * r; }
  int effectiveness(int r) const noexcept { return classes + kRotorConditions * rotors + r; }
};

// Logits (h.outputs()) to what they say: the classes' softmax, each rotor's
// condition softmax and each rotor's effectiveness sigmoid, in place order.
template <typename Scalar>
void activate(const Scalar* logits, const Heads& h, Scalar* out) noexcept {
  softmax(logits, h.classes, out);
  for (int r = 0; r < h.rotors; ++r) {
    softmax(logits + h.rotor_condition(r), kRotorConditions, out + h.rotor_condition(r));
    out[h.effectiveness(r)] = Scalar(1) / (Scalar(1) + std::exp(-logits[h.effectiveness(r)]));
  }
}

// Rotor r's most probable condition (0-5) from its six outputs (logits or
// probabilities: the same argmax; the lowest on ties).
template <typename Scalar>
int rotor_condition_of(const Scalar* outputs, const Heads& h, int r) noexcept {
  const Scalar* c = outputs + h.rotor_condition(r);
  int best = 0;
  for (int k = 1; k < kRotorConditions; ++k)
    if (c[k] > c[best]) best = k;
  return best;
}

// The same from its six probabilities (activate()'s), each fault condition's
// weighed by weight[condition - 1] first (the decision rule's condition
// weights, labels::ConditionWeights; nominal's is 1), so that a rotor's
// condition is decided as the label is.
template <typename Scalar>
int rotor_condition_of(const Scalar* probabilities, const Heads& h, int r, const double* weight) noexcept {
  const Scalar* c = probabilities + h.rotor_condition(r);
  int best = 0;
  double top = static_cast<double>(c[0]);
  for (int k = 1; k < kRotorConditions; ++k) {
    const double v = weight[k - 1] * static_cast<double>(c[k]);
    if (v > top) {
      top = v;
      best = k;
    }
  }
  return best;
}

// log(1 + exp(z)) without overflow.
template <typename Scalar>
Scalar softplus(Scalar z) noexcept {
  return z > 0 ? z + std::log1p(std::exp(-z)) : std::log1p(std::exp(z));
}

// The loss of one sample (above) with its label and per-rotor truth; with
// grad, also writes scale x dLoss/dlogits (h.outputs() scalars).
template <typename Scalar>
Scalar head_loss(const Scalar* logits, const Heads& h, int label, const RotorTruth* truth, Scalar* grad = nullptr,
                 Scalar scale = 1) noexcept {
  Scalar loss = cross_entropy(logits, h.classes, label, grad, scale);
  if (h.rotors == 0 || truth == nullptr) return loss;
  const Scalar wc = Scalar(h.condition_weight) / Scalar(h.rotors), we = Scalar(h.effectiveness_weight) / Scalar(h.rotors);
  for (int r = 0; r < h.rotors; ++r) {
    const int at = h.rotor_condition(r);
    loss += wc * cross_entropy(logits + at, kRotorConditions, int(truth->condition[std::size_t(r)]),
                               grad != nullptr ? grad + at : nullptr, scale * wc);
    const Scalar z = logits[h.effectiveness(r)], e = Scalar(truth->effectiveness_of(r));
    // BCE(sigmoid(z), e) = softplus(z) - e z, less its minimum (the target's
    // own entropy), so that a perfect estimate costs 0.
    const Scalar best = (e > 0 ? e * std::log(e) : Scalar(0)) + (e < 1 ? (1 - e) * std::log(1 - e) : Scalar(0));
    loss += we * (softplus(z) - e * z + best);
    if (grad != nullptr) grad[h.effectiveness(r)] = scale * we * (Scalar(1) / (Scalar(1) + std::exp(-z)) - e);
  }
  return loss;
}

}  // namespace rotorguard::cnn
