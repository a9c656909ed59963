// Analytic gradients against central differences for every layer kind and the
// loss. The check runs on BasicNetwork<double>, the same code as the float
// network: with eps = 1e-6 the difference quotient's truncation error is
// ~eps^2 |f'''| ~ 1e-12 and its rounding error ~1e-16 / eps ~ 1e-10, so a
// tolerance of 1e-7 (absolute + relative) has three decades of margin yet catches
// any indexing or padding slip, which is O(gradient). In float the same quotient
// would carry ~1e-7 / eps of rounding noise. The float build is then compared with
// the double one on the same parameters and inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <ostream>
#include <set>
#include <string>
#include <vector>

#include "cnn/heads.hpp"
#include "cnn/loss.hpp"
#include "cnn/network.hpp"
#include "test_support.hpp"

namespace rotorguard::cnn {
namespace {

using test::random_labels;
using test::random_values;

constexpr double kEps = 1e-6;

bool within(double analytic, double numeric, double tolerance) {
  return std::abs(analytic - numeric) <= tolerance * (1.0 + std::abs(numeric));
}

// grad[j] = scale x d loss() / d values[j] by central differences, for every j.
template <class Loss>
void expect_central_differences(std::vector<double>& values, const Loss& loss, const std::vector<double>& grad,
                                double scale) {
  for (std::size_t j = 0; j < values.size(); ++j) {
    const double saved = values[j];
    values[j] = saved + kEps;
    const double up = loss();
    values[j] = saved - kEps;
    const double down = loss();
    values[j] = saved;
    EXPECT_TRUE(within(grad[j], scale * (up - down) / (2 * kEps), 1e-7)) << j;
  }
}

struct GradCase {
  std::string name;
  NetworkSpec spec;
  int channels = 3, window = 16, classes = 4;
};

std::vector<GradCase> cases() {
  using L = LayerSpec;
  return {
      {"CausalConv", {L::conv1d(4, 3), L::flatten(), L::dense()}},
      {"DilatedConvTanhGlobalAvgPool", {L::conv1d(4, 3, 2), L::tanh(), L::conv1d(3, 2, 3), L::global_avg_pool(), L::dense()}},
      {"CentredEvenKernelLastStep", {L::conv1d(4, 4, 2, false), L::last_step(), L::dense()}},
      {"DilationReachingPastTheWindow", {L::conv1d(2, 3, 8), L::flatten(), L::dense()}},
      {"MaxPoolStride2", {L::conv1d(4, 3), L::max_pool1d(3, 2), L::flatten(), L::dense()}},
      {"AvgPoolStride3", {L::conv1d(4, 3), L::avg_pool1d(4, 3), L::flatten(), L::dense()}},
      {"ReLUDenseHidden", {L::conv1d(5, 3), L::relu(), L::global_avg_pool(), L::dense(6), L::relu(), L::dense()}},
      {"DenseOnTheWindowTanh", {L::dense(5), L::tanh(), L::dense()}, 2, 5, 3},
      {"MultiplyHalvesAfterALinearConv", {L::conv1d(6, 3, 2), L::multiply(), L::avg_pool1d(2), L::conv1d(4, 3), L::relu(), L::global_avg_pool(), L::dense()}},
      {"CausalStackLastStep", {L::conv1d(4, 3, 2), L::relu(), L::conv1d(4, 3, 4), L::relu(), L::last_step(), L::dense()}},
  };
}

// A fixed batch with sample and class weights, and the loss of a network on it.
template <typename Scalar>
struct Problem {
  explicit Problem(const GradCase& c)
      : net(c.spec, c.channels, c.window, c.classes, 7),
        n(3),
        x(random_values<Scalar>(std::size_t(n) * c.channels * c.window, 11)),
        labels(random_labels(std::size_t(n), c.classes, 12)),
        sample_weights{Scalar(0.5), Scalar(1.5), Scalar(1)},
        class_weights(random_values<Scalar>(std::size_t(c.classes), 13, 1.0)) {
    for (auto& w : class_weights) w = Scalar(1) + w * Scalar(0.8);  // in [0.2, 1.8): unequal, positive
  }

  double loss() {
    const std::vector<Scalar> logits = net.forward(x.data(), n);
    return weighted_cross_entropy(logits.data(), n, net.classes(), labels.data(), sample_weights.data(),
                                  class_weights.data(), static_cast<Scalar*>(nullptr));
  }

  // dLoss/dparameters and dLoss/dx.
  void gradients(std::vector<Scalar>& params, std::vector<Scalar>& input) {
    net.zero_gradients();
    const std::vector<Scalar> logits = net.forward(x.data(), n);
    std::vector<Scalar> grad_logits(logits.size());
    weighted_cross_entropy(logits.data(), n, net.classes(), labels.data(), sample_weights.data(), class_weights.data(),
                           grad_logits.data());
    input.assign(x.size(), Scalar(0));
    net.backward(grad_logits.data(), input.data());
    params.assign(net.gradients().begin(), net.gradients().end());
  }

  BasicNetwork<Scalar> net;
  int n;
  std::vector<Scalar> x;
  std::vector<int> labels;
  std::vector<Scalar> sample_weights, class_weights;
};

// Central difference of the loss in `value`.
template <typename Scalar>
double numeric_derivative(Problem<Scalar>& p, Scalar& value) {
  const Scalar saved = value;
  value = saved + Scalar(kEps);
  const double up = p.loss();
  value = saved - Scalar(kEps);
  const double down = p.loss();
  value = saved;
  return (up - down) / (2 * kEps);
}

void PrintTo(const GradCase& c, std::ostream* os) { *os << c.name; }

class GradientCheck : public ::testing::TestWithParam<GradCase> {};

TEST_P(GradientCheck, ParameterAndInputGradientsMatchCentralDifferences) {
  Problem<double> p(GetParam());
  std::vector<double> grad_params, grad_input;
  p.gradients(grad_params, grad_input);
  double largest = 0;
  for (std::size_t j = 0; j < grad_params.size(); ++j) {
    const double numeric = numeric_derivative(p, p.net.parameter_data()[j]);
    EXPECT_TRUE(within(grad_params[j], numeric, 1e-7))
        << "parameter " << j << ": analytic " << grad_params[j] << ", numeric " << numeric;
    largest = std::max(largest, std::abs(numeric));
  }
  for (std::size_t j = 0; j < grad_input.size(); ++j) {
    const double numeric = numeric_derivative(p, p.x[j]);
    EXPECT_TRUE(within(grad_input[j], numeric, 1e-7))
        << "input " << j << ": analytic " << grad_input[j] << ", numeric " << numeric;
  }
  EXPECT_GT(largest, 1e-3);  // the check compared real gradients, not zeros
}

TEST_P(GradientCheck, FloatBuildAgreesWithTheDoubleBuild) {
  Problem<float> f(GetParam());
  Problem<double> d(GetParam());
  // The same (float-representable) parameters, inputs and weights in both.
  const std::vector<float> params = f.net.flat_parameters();
  d.net.set_flat_parameters(std::vector<double>(params.begin(), params.end()));
  d.x.assign(f.x.begin(), f.x.end());
  d.class_weights.assign(f.class_weights.begin(), f.class_weights.end());
  std::vector<float> gf_params, gf_input;
  std::vector<double> gd_params, gd_input;
  f.gradients(gf_params, gf_input);
  d.gradients(gd_params, gd_input);
  // float32 rounding through a few layers: ~1e-6 relative; 1e-4 of the largest gradient is loose enough.
  double scale = 0;
  for (double g : gd_params) scale = std::max(scale, std::abs(g));
  for (std::size_t j = 0; j < gd_params.size(); ++j) EXPECT_NEAR(gf_params[j], gd_params[j], 1e-4 * scale) << j;
  for (std::size_t j = 0; j < gd_input.size(); ++j) EXPECT_NEAR(gf_input[j], gd_input[j], 1e-4 * scale) << j;
  EXPECT_NEAR(f.loss(), d.loss(), 1e-5 * d.loss());
}

INSTANTIATE_TEST_SUITE_P(EveryLayerKind, GradientCheck, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<GradCase>& param) { return param.param.name; });

TEST(GradientCheckCases, CoverEveryLayerKind) {
  std::set<LayerKind> seen;
  bool centred = false, dilated = false, strided = false;
  for (const GradCase& c : cases()) {
    for (const LayerSpec& l : c.spec) {
      seen.insert(l.kind);
      centred |= l.kind == LayerKind::kConv1D && !l.causal;
      dilated |= l.kind == LayerKind::kConv1D && l.dilation > 1;
      strided |= (l.kind == LayerKind::kMaxPool1D || l.kind == LayerKind::kAvgPool1D) && l.stride > 1 && l.stride != l.size;
    }
  }
  EXPECT_EQ(seen.size(), 10u);  // every LayerKind
  EXPECT_TRUE(centred && dilated && strided);
}

TEST(LossGradient, WeightedCrossEntropyMatchesCentralDifferences) {
  const int n = 5, classes = 6;
  std::vector<double> logits = random_values<double>(n * classes, 21, 4.0);
  logits[3] = 60.0;  // a dominant logit: exp(60) would lose everything but for the max shift
  const std::vector<int> labels = random_labels(n, classes, 22);
  const std::vector<double> sample_weights{1.0, 0.25, 2.0, 0.0, 1.0};
  const std::vector<double> class_weights{1.0, 3.0, 0.5, 1.0, 2.0, 0.1};
  const auto loss = [&] {
    return weighted_cross_entropy(logits.data(), n, classes, labels.data(), sample_weights.data(), class_weights.data(),
                                  static_cast<double*>(nullptr));
  };
  std::vector<double> grad(logits.size());
  weighted_cross_entropy(logits.data(), n, classes, labels.data(), sample_weights.data(), class_weights.data(), grad.data());
  expect_central_differences(logits, loss, grad, 1.0);
  // Sample 3 has weight 0: no gradient.
  for (int k = 0; k < classes; ++k) EXPECT_EQ(grad[3 * classes + k], 0.0);
}

// The per-rotor heads' loss (cnn/heads.hpp): its gradient against central
// differences, 0 at a perfect estimate of the effectiveness, and activate()'s
// softmaxes and sigmoids.
TEST(LossGradient, RotorHeadLossMatchesCentralDifferences) {
  const Heads h{21, 4, 0.5f, 2.0f};
  ASSERT_EQ(h.outputs(), 21 + 28);
  std::vector<double> logits = random_values<double>(std::size_t(h.outputs()), 31, 3.0);
  RotorTruth truth;
  truth.condition = {0, 2, 5, 1};
  truth.effectiveness = {255, 153, 0, 230};  // 1, 0.6, 0, 0.9
  const int label = 7;
  const auto loss = [&] { return head_loss(logits.data(), h, label, &truth); };
  std::vector<double> grad(logits.size());
  const double value = head_loss(logits.data(), h, label, &truth, grad.data(), 0.5);
  EXPECT_DOUBLE_EQ(value, loss());
  expect_central_differences(logits, loss, grad, 0.5);
  // Effectiveness logits at exactly the truth (0.6 = sigmoid(log 1.5)) and
  // every condition and class logit aside: the effectiveness terms add nothing.
  std::vector<double> z(std::size_t(h.outputs()), 0.0);
  z[std::size_t(h.effectiveness(0))] = 50, z[std::size_t(h.effectiveness(1))] = std::log(0.6 / 0.4);
  z[std::size_t(h.effectiveness(2))] = -50, z[std::size_t(h.effectiveness(3))] = std::log(0.9 / 0.1);
  truth.effectiveness = {255, 153, 0, 0};
  truth.effectiveness[3] = RotorTruth::quantise(0.9);
  const double e3 = truth.effectiveness_of(3);
  z[std::size_t(h.effectiveness(3))] = std::log(e3 / (1 - e3));
  const double classes_and_conditions =
      cross_entropy(z.data(), 21, label) +
      0.5 / 4 * (cross_entropy(z.data() + h.rotor_condition(0), 6, 0) + cross_entropy(z.data() + h.rotor_condition(1), 6, 2) +
                 cross_entropy(z.data() + h.rotor_condition(2), 6, 5) + cross_entropy(z.data() + h.rotor_condition(3), 6, 1));
  EXPECT_NEAR(head_loss(z.data(), h, label, &truth), classes_and_conditions, 1e-9);
  std::vector<double> p(z.size());
  activate(z.data(), h, p.data());
  EXPECT_NEAR(p[0], 1.0 / 21, 1e-12);
  EXPECT_NEAR(p[std::size_t(h.rotor_condition(2)) + 3], 1.0 / 6, 1e-12);
  EXPECT_NEAR(p[std::size_t(h.effectiveness(1))], 0.6, 1e-12);
  EXPECT_NEAR(p[std::size_t(h.effectiveness(0))], 1.0, 1e-12);
  // Without rotor truth (or heads) it is the classes' cross-entropy alone.
  EXPECT_DOUBLE_EQ(head_loss(z.data(), h, label, nullptr), cross_entropy(z.data(), 21, label));
}

// A rotor's condition under the decision rule's weights: rotor 2's six
// probabilities nominal 0.5, loss of signal 0.3, failure 0.2. Unweighted
// nominal wins; failure x3 (0.6) wins; loss of signal x0.5 is no matter then.
TEST(RotorHeads, AConditionsWeightDecidesARotorsConditionAsTheLabels) {
  const Heads h{21, 4, 1.0f, 1.0f};
  std::vector<float> p(std::size_t(h.outputs()), 0.0f);
  float* c = p.data() + h.rotor_condition(1);
  c[0] = 0.5f, c[4] = 0.3f, c[5] = 0.2f;
  const double none[5] = {1, 1, 1, 1, 1}, failure3[5] = {1, 1, 1, 0.5, 3}, loss2[5] = {1, 1, 1, 2, 1};
  EXPECT_EQ(rotor_condition_of(p.data(), h, 1), 0);
  EXPECT_EQ(rotor_condition_of(p.data(), h, 1, none), 0);
  EXPECT_EQ(rotor_condition_of(p.data(), h, 1, failure3), 5);
  EXPECT_EQ(rotor_condition_of(p.data(), h, 1, loss2), 4);
  EXPECT_EQ(rotor_condition_of(p.data(), h, 0, failure3), 0);  // another rotor's outputs are all 0: nominal
}

TEST(LossGradient, CrossEntropyIsStableForHugeLogits) {
  const float logits[3] = {1000.0f, -1000.0f, 999.0f};
  float grad[3];
  // -log(e^-1 / (1 + e^-1)) = log(1 + e) for the third class.
  EXPECT_NEAR(cross_entropy(logits, 3, 2, grad), std::log1p(std::exp(1.0)), 1e-5);
  EXPECT_FLOAT_EQ(grad[0], 1.0f / (1.0f + std::exp(-1.0f)));
  EXPECT_FLOAT_EQ(grad[1], 0.0f);
  EXPECT_NEAR(grad[2], 1.0f / (1.0f + std::exp(1.0f)) - 1.0f, 1e-6);
  float p[3];
  softmax(logits, 3, p);
  EXPECT_FLOAT_EQ(p[0] + p[1] + p[2], 1.0f);
}

TEST(Multiply, MultipliesTheTwoHalvesAndRefusesAnOddChannelCount) {
  // Input 4 x 2 straight into multiply: out[c][t] = in[c][t] * in[c + 2][t].
  Network net({LayerSpec::multiply(), LayerSpec::flatten(), LayerSpec::dense(2)}, 4, 2, 2, 1);
  std::vector<float> params(net.parameter_count(), 0.0f);
  params[0] = 1.0f;  // dense output 0 = out[0][0]
  params[1 * 4 + 3] = 1.0f;  // dense output 1 = out[1][1]
  net.set_flat_parameters(params);
  const std::vector<float> x{1, 2, 3, 4, 5, 6, 7, 8};  // [c][t]: c0 = (1,2), c1 = (3,4), c2 = (5,6), c3 = (7,8)
  const std::vector<float> logits = net.forward(x.data(), 1);
  EXPECT_FLOAT_EQ(logits[0], 1 * 5);
  EXPECT_FLOAT_EQ(logits[1], 4 * 8);
  try {
    Network odd({LayerSpec::conv1d(3, 2), LayerSpec::multiply(), LayerSpec::flatten(), LayerSpec::dense()}, 2, 8, 2, 1);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("multiply on input 3 x 8: needs an even channel count"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace rotorguard::cnn
