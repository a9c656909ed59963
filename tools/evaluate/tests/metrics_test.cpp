// Window figures on hand-made predictions: labels, confusion counts, precision,
// recall, F1, ROC AUC with ties, nearest-rank percentiles, metrics.json.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "dynamics/rotor_fault.hpp"
#include "evaluate/labels.hpp"
#include "evaluate/metrics.hpp"
#include "helpers.hpp"
#include "process.hpp"

namespace rotorguard::evaluate::testing {
namespace {

constexpr double kEps = 1e-12;

TEST(Labels, IndexFormulaAndNames) {
  EXPECT_EQ(label_of(1, 1), 1);
  EXPECT_EQ(label_of(2, 5), 10);
  EXPECT_EQ(label_of(4, 5), 20);
  EXPECT_EQ(label_of(3, 0), 0);
  for (int r = 1; r <= kRotors; ++r) {
    for (int c = 1; c <= kFaultConditions; ++c) {
      const int l = label_of(r, c);
      EXPECT_EQ(condition_of(l), c);
      EXPECT_EQ(rotor_of(l), r);
      // The same spelling as the recording's labels.
      EXPECT_EQ(label_name(l), dynamics::label_name(static_cast<dynamics::FaultCondition>(c), r));
    }
  }
  EXPECT_EQ(condition_of(0), 0);
  EXPECT_EQ(label_name(0), "hover");
  EXPECT_EQ(label_name(10), "rotor 2 failure");
  EXPECT_EQ(label_name(14), "rotor 3 loss signal");
  EXPECT_EQ(condition_names(), (std::vector<std::string>{"hover", "stabilize", "abrupt", "destabilize", "loss signal",
                                                         "failure"}));
  EXPECT_EQ(label_names().size(), 21u);
}

TEST(Predictions, ArgmaxAndMargin) {
  std::array<float, kLabels> p{};
  p[3] = 0.5f;
  p[7] = 0.3f;
  p[9] = 0.2f;
  EXPECT_EQ(predicted_label(p), 3);
  EXPECT_FLOAT_EQ(margin(p), 0.2f);
  p[7] = 0.5f;  // a tie: the lower index, margin 0
  EXPECT_EQ(predicted_label(p), 3);
  EXPECT_FLOAT_EQ(margin(p), 0.0f);
}

// With a decision rule, a fault label below the minimum is hover; hover
// itself and a fault above it stay.
TEST(Predictions, AFaultLabelBelowTheMinimumIsHover) {
  std::array<float, kLabels> p{};
  p[0] = 0.3f;
  p[3] = 0.45f;
  p[9] = 0.25f;
  EXPECT_EQ(predicted_label(p, 0.0), 3);
  EXPECT_EQ(predicted_label(p, 0.4), 3);
  EXPECT_EQ(predicted_label(p, 0.5), 0);
  p[0] = 0.6f, p[3] = 0.3f, p[9] = 0.1f;
  EXPECT_EQ(predicted_label(p, 0.5), 0);
  // And in the figures: a window's fault call below the rule is a hover call.
  std::vector<WindowPrediction> w = {window(1, 10, 0, 0), window(1, 20, 0, 5)};
  w[1].probabilities.fill(0.0f);
  w[1].probabilities[5] = 0.4f, w[1].probabilities[0] = 0.35f, w[1].probabilities[1] = 0.25f;
  EvalOptions o;
  EXPECT_EQ(compute_metrics(w, {}, o).labels.confusion[0][5], 1u);
  o.min_fault_probability = 0.5;
  const Metrics m = compute_metrics(w, {}, o);
  EXPECT_EQ(m.labels.confusion[0][5], 0u);
  EXPECT_EQ(m.labels.confusion[0][0], 2u);
  EXPECT_DOUBLE_EQ(m.labels.accuracy, 1.0);
}

// An unlabelled flight (imported without a label): its windows are in no
// class figure and its alarms are counted apart, not as false alarms.
TEST(Classification, AnUnlabelledFlightCountsOnlyItsAlarms) {
  std::vector<WindowPrediction> w;
  for (int k = 0; k < 20; ++k) w.push_back(window(1, 10.0 * k, 0, 0));       // nominal, all right
  for (int k = 0; k < 20; ++k) w.push_back(window(2, 10.0 * k, 0, k < 15 ? 5 : 0));  // "hover" truth, 150 ms of failure calls
  FlightSummary a, b;
  a.flight = 1, a.flown_s = 3600;
  b.flight = 2, b.flown_s = 1800, b.labelled = false;
  const Metrics m = compute_metrics(w, {a, b}, {});
  EXPECT_DOUBLE_EQ(m.conditions.accuracy, 1.0) << "the unlabelled flight's windows are not scored";
  EXPECT_EQ(m.labels.confusion[0][0], 20u);
  EXPECT_EQ(m.nominal_flights, 1u);
  EXPECT_EQ(m.false_alarms.overall.alarms, 0u);
  EXPECT_DOUBLE_EQ(m.false_alarms.overall.hours, 1.0);
  EXPECT_EQ(m.unlabelled.flights, 1u);
  EXPECT_EQ(m.unlabelled.alarms, 1u);
  EXPECT_DOUBLE_EQ(m.unlabelled.hours, 0.5);
  b.labelled = true;  // the same flight labelled nominal: a false alarm, and wrong windows
  const Metrics n = compute_metrics(w, {a, b}, {});
  EXPECT_EQ(n.false_alarms.overall.alarms, 1u);
  EXPECT_LT(n.conditions.accuracy, 1.0);
}

// A condition's own threshold: label 4 (rotor 1 loss signal) at 0.6 is hover
// under loss_signal=0.7 while label 5 (rotor 1 failure) at 0.6 is not, and
// the common threshold still holds for the conditions without their own.
TEST(Decision, AConditionsOwnThresholdOverridesTheCommonOne) {
  std::array<float, kLabels> p{};
  labels::ConditionThresholds own = labels::kNoConditionThresholds;
  labels::set_condition_threshold(own, "loss_signal=0.7", "--x");
  p[4] = 0.6f, p[0] = 0.4f;
  EXPECT_EQ(predicted_label(p, 0.5), 4);
  EXPECT_EQ(predicted_label(p, 0.5, own), 0);
  p[4] = 0.75f, p[0] = 0.25f;
  EXPECT_EQ(predicted_label(p, 0.5, own), 4);
  p.fill(0.0f);
  p[5] = 0.6f, p[0] = 0.4f;
  EXPECT_EQ(predicted_label(p, 0.5, own), 5);
  EXPECT_EQ(predicted_label(p, 0.65, own), 0);
  // Its own may be lower than the common one.
  labels::set_condition_threshold(own, "failure=0.3", "--x");
  p[5] = 0.4f, p[0] = 0.35f, p[1] = 0.25f;
  EXPECT_EQ(predicted_label(p, 0.5), 0);
  EXPECT_EQ(predicted_label(p, 0.5, own), 5);
  // A 6-condition output: index k is condition k.
  const float six[6] = {0.3f, 0.0f, 0.0f, 0.0f, 0.65f, 0.05f};
  EXPECT_EQ(labels::decide_label(six, 6, 0.5, own), 0);
  EXPECT_EQ(labels::decide_label(six, 6, 0.5, labels::kNoConditionThresholds), 4);
  for (const char* bad : {"loss_signal", "loss signal=0.7", "failure=1", "failure=-0.1", "abrupt=x", "=0.5"}) {
    EXPECT_THROW(labels::set_condition_threshold(own, bad, "--min-fault-probability-for"), std::runtime_error) << bad;
  }
  try {
    labels::set_condition_threshold(own, "stabilise=0.5", "--min-fault-probability-for");
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("--min-fault-probability-for stabilise=0.5: expected COND=P"), std::string::npos)
        << e.what();
  }
  // And in the figures.
  std::vector<WindowPrediction> w = {window(1, 10, 0, 0), window(1, 20, 0, 4)};
  w[1].probabilities.fill(0.0f);
  w[1].probabilities[4] = 0.6f, w[1].probabilities[0] = 0.4f;
  EvalOptions o;
  o.min_fault_probability = 0.5;
  EXPECT_EQ(compute_metrics(w, {}, o).labels.confusion[0][4], 1u);
  o.min_fault_probability_for = labels::kNoConditionThresholds;
  o.min_fault_probability_for[3] = 0.7;
  EXPECT_EQ(compute_metrics(w, {}, o).labels.confusion[0][4], 0u);
}

// A condition's weight shifts the prior: worked by hand, hover 0.5, rotor 1
// stabilize 0.3, rotor 1 failure 0.2. Failure x3 weighs 0.6 against hover's
// 0.5 and wins; its share of the weighted total (0.5 + 0.3 + 0.6 = 1.4) is
// 0.43, so a threshold of 0.45 makes it hover and one of 0.4 keeps it.
// Weights of 1 are the rule without them; a weight below 1 lowers a label.
TEST(Decision, AConditionsWeightShiftsItsLabelsBeforeTheArgmaxAndTheThreshold) {
  std::array<float, kLabels> p{};
  p[0] = 0.5f, p[1] = 0.3f, p[5] = 0.2f;
  labels::ConditionWeights w = labels::kNoConditionWeights;
  EXPECT_EQ(predicted_label(p, 0.0, labels::kNoConditionThresholds, w), 0);
  labels::set_condition_weight(w, "failure=3", "--weight-for");
  EXPECT_EQ(w[4], 3.0);
  EXPECT_EQ(predicted_label(p, 0.0, labels::kNoConditionThresholds, w), 5);
  EXPECT_EQ(predicted_label(p, 0.4, labels::kNoConditionThresholds, w), 5);
  EXPECT_EQ(predicted_label(p, 0.45, labels::kNoConditionThresholds, w), 0);
  labels::ConditionThresholds own = labels::kNoConditionThresholds;
  own[4] = 0.45;  // failure's own threshold, on the weighted share as well
  EXPECT_EQ(predicted_label(p, 0.0, own, w), 0);
  // A tie (values exact in binary: 0.25 x 2 = 0.125 x 4 = 0.5) goes to the lower label.
  p.fill(0.0f);
  p[0] = 0.25f, p[1] = 0.25f, p[5] = 0.125f;
  labels::set_condition_weight(w, "stabilize=2", "--weight-for");
  labels::set_condition_weight(w, "failure=4", "--weight-for");
  EXPECT_EQ(predicted_label(p, 0.0, labels::kNoConditionThresholds, w), 1);
  p[1] = 0.125f;  // stabilize 0.25 now ties hover's 0.25 below failure's 0.5
  EXPECT_EQ(predicted_label(p, 0.0, labels::kNoConditionThresholds, w), 5);
  // Below 1: failure's 0.5 x 0.5 = 0.25 falls under hover's 0.3.
  w = labels::kNoConditionWeights;
  p[0] = 0.3f, p[1] = 0.2f, p[5] = 0.5f;
  EXPECT_EQ(predicted_label(p), 5);
  labels::set_condition_weight(w, "failure=0.5", "--weight-for");
  EXPECT_EQ(predicted_label(p, 0.0, labels::kNoConditionThresholds, w), 0);
  // A 6-condition output: index k is condition k.
  const float six[6] = {0.5f, 0.0f, 0.0f, 0.0f, 0.2f, 0.3f};
  EXPECT_EQ(labels::decide_label(six, 6, 0.0, labels::kNoConditionThresholds), 0);
  labels::ConditionWeights loss = labels::kNoConditionWeights;
  loss[3] = 3.0;
  EXPECT_EQ(labels::decide_label(six, 6, 0.0, labels::kNoConditionThresholds, loss), 4);
  for (const char* bad : {"failure=0", "failure=1001", "failure=-1", "fail=2", "failure"}) {
    EXPECT_THROW(labels::set_condition_weight(w, bad, "--weight-for"), std::runtime_error) << bad;
  }
  // And in the figures: the window of truth hover, predicted failure once weighed.
  std::vector<WindowPrediction> windows = {window(1, 10, 0, 0)};
  windows[0].probabilities.fill(0.0f);
  windows[0].probabilities[0] = 0.5f, windows[0].probabilities[1] = 0.3f, windows[0].probabilities[5] = 0.2f;
  EvalOptions o;
  EXPECT_EQ(compute_metrics(windows, {}, o).labels.confusion[0][0], 1u);
  o.condition_weight[4] = 3.0;
  EXPECT_EQ(compute_metrics(windows, {}, o).labels.confusion[0][5], 1u);
}

// Ten windows (truth -> predicted): 0->0 x3, 0->1, 1->1 x2, 1->6, 6->6, 10->5 x2.
std::vector<WindowPrediction> confusion_windows() {
  std::vector<WindowPrediction> w;
  const std::pair<int, int> pairs[] = {{0, 0}, {0, 0}, {0, 0}, {0, 1}, {1, 1}, {1, 1}, {1, 6}, {6, 6}, {10, 5}, {10, 5}};
  double t = 0;
  for (const auto& [truth, pred] : pairs) w.push_back(window(1, t += 10, truth, pred));
  return w;
}

TEST(Classification, ConfusionCounts21And6) {
  const Metrics m = compute_metrics(confusion_windows(), {}, {});
  EXPECT_EQ(m.windows, 10u);
  const auto& c21 = m.labels.confusion;
  ASSERT_EQ(c21.size(), 21u);
  EXPECT_EQ(c21[0][0], 3u);
  EXPECT_EQ(c21[0][1], 1u);
  EXPECT_EQ(c21[1][1], 2u);
  EXPECT_EQ(c21[1][6], 1u);
  EXPECT_EQ(c21[6][6], 1u);
  EXPECT_EQ(c21[10][5], 2u);
  std::uint64_t total = 0;
  for (const auto& row : c21) {
    for (std::uint64_t v : row) total += v;
  }
  EXPECT_EQ(total, 10u);
  EXPECT_NEAR(m.labels.accuracy, 0.6, kEps);

  // Conditions: hover 0, stabilize 1 (labels 1 and 6), failure 5 (labels 5 and 10).
  const std::vector<std::vector<std::uint64_t>> c6 = {{3, 1, 0, 0, 0, 0}, {0, 4, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0},
                                                      {0, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 2}};
  EXPECT_EQ(m.conditions.confusion, c6);
  EXPECT_NEAR(m.conditions.accuracy, 0.9, kEps);
}

TEST(Classification, PrecisionRecallF1) {
  const Metrics m = compute_metrics(confusion_windows(), {}, {});
  const auto& pc = m.labels.per_class;
  // hover: TP 3, FP 0, FN 1.
  EXPECT_NEAR(pc[0].precision, 1.0, kEps);
  EXPECT_NEAR(pc[0].recall, 0.75, kEps);
  EXPECT_NEAR(pc[0].f1, 6.0 / 7.0, kEps);
  EXPECT_EQ(pc[0].support, 4u);
  // rotor 1 stabilize: TP 2, FP 1, FN 1.
  EXPECT_NEAR(pc[1].precision, 2.0 / 3.0, kEps);
  EXPECT_NEAR(pc[1].recall, 2.0 / 3.0, kEps);
  EXPECT_NEAR(pc[1].f1, 2.0 / 3.0, kEps);
  // rotor 2 stabilize: TP 1, FP 1, FN 0.
  EXPECT_NEAR(pc[6].precision, 0.5, kEps);
  EXPECT_NEAR(pc[6].recall, 1.0, kEps);
  EXPECT_NEAR(pc[6].f1, 2.0 / 3.0, kEps);
  // rotor 2 failure: never predicted (precision undefined), recall 0, F1 0.
  EXPECT_TRUE(std::isnan(pc[10].precision));
  EXPECT_NEAR(pc[10].recall, 0.0, kEps);
  EXPECT_NEAR(pc[10].f1, 0.0, kEps);
  EXPECT_EQ(pc[10].support, 2u);
  // rotor 1 failure: predicted twice, never true: precision 0, recall undefined.
  EXPECT_NEAR(pc[5].precision, 0.0, kEps);
  EXPECT_TRUE(std::isnan(pc[5].recall));
  EXPECT_NEAR(pc[5].f1, 0.0, kEps);
  // Neither present nor predicted.
  EXPECT_TRUE(std::isnan(pc[20].f1));
  // Macro over the 4 supported labels {0, 1, 6, 10}; 10's undefined precision counts 0.
  EXPECT_NEAR(m.labels.macro_precision, (1.0 + 2.0 / 3.0 + 0.5 + 0.0) / 4, kEps);
  EXPECT_NEAR(m.labels.macro_recall, (0.75 + 2.0 / 3.0 + 1.0 + 0.0) / 4, kEps);
  EXPECT_NEAR(m.labels.macro_f1, (6.0 / 7.0 + 2.0 / 3.0 + 2.0 / 3.0 + 0.0) / 4, kEps);
  // Conditions: stabilize TP 4, FP 1, FN 0.
  EXPECT_NEAR(m.conditions.per_class[1].precision, 0.8, kEps);
  EXPECT_NEAR(m.conditions.per_class[1].recall, 1.0, kEps);
  EXPECT_NEAR(m.conditions.per_class[1].f1, 8.0 / 9.0, kEps);
}

TEST(RocAuc, TiesCountHalf) {
  // Positives 0.5, 0.5; negatives 0.5, 0.1. Pairs: (0.5 vs 0.5) 1/2 twice, (0.5 vs 0.1) 1 twice: 3/4.
  EXPECT_NEAR(detail::roc_auc({0.5, 0.5, 0.5, 0.1}, {true, true, false, false}), 0.75, kEps);
  // Positives 0.9, 0.4; negatives 0.4, 0.6: 1 + 1 + 1/2 + 0 = 2.5 of 4.
  EXPECT_NEAR(detail::roc_auc({0.9, 0.4, 0.4, 0.6}, {true, true, false, false}), 0.625, kEps);
  EXPECT_NEAR(detail::roc_auc({0.9, 0.8, 0.1}, {true, true, false}), 1.0, kEps);
  EXPECT_NEAR(detail::roc_auc({0.1, 0.8, 0.9}, {true, false, false}), 0.0, kEps);
  EXPECT_NEAR(detail::roc_auc({0.3, 0.3, 0.3}, {true, false, false}), 0.5, kEps);
  EXPECT_TRUE(std::isnan(detail::roc_auc({0.3, 0.4}, {true, true})));
  EXPECT_TRUE(std::isnan(detail::roc_auc({0.3, 0.4}, {false, false})));
}

TEST(RocAuc, CurveCornersAndDownsampling) {
  const RocCurve c = detail::roc_curve({0.5, 0.5, 0.5, 0.1}, {true, true, false, false});
  EXPECT_EQ(c.fpr, (std::vector<double>{0, 0.5, 1}));
  EXPECT_EQ(c.tpr, (std::vector<double>{0, 1, 1}));

  std::vector<double> scores;
  std::vector<bool> positive;
  for (int i = 0; i < 5000; ++i) {
    scores.push_back(i);
    positive.push_back(i % 3 == 0);
  }
  const RocCurve big = detail::roc_curve(scores, positive);
  ASSERT_LE(big.fpr.size(), kRocPoints);
  ASSERT_GE(big.fpr.size(), 2u);
  EXPECT_EQ(big.fpr.front(), 0.0);
  EXPECT_EQ(big.tpr.front(), 0.0);
  EXPECT_EQ(big.fpr.back(), 1.0);
  EXPECT_EQ(big.tpr.back(), 1.0);
  for (std::size_t i = 1; i < big.fpr.size(); ++i) {
    EXPECT_GE(big.fpr[i], big.fpr[i - 1]);
    EXPECT_GE(big.tpr[i], big.tpr[i - 1]);
  }
}

TEST(RocAuc, PerClassFromProbabilities) {
  const Metrics m = compute_metrics(confusion_windows(), {}, {});
  // hover's score p[0]: 0.9 for the 3 windows predicted hover, 0.005 elsewhere. Its
  // 4 positives against 6 negatives (all 0.005): 3 x 6 wins + 6 ties / 2 = 21 of 24.
  EXPECT_NEAR(m.labels.auc[0], 21.0 / 24.0, 1e-9);
  EXPECT_NEAR(m.conditions.auc[0], 21.0 / 24.0, 1e-9);
  // No window is abrupt: undefined, and no curve.
  EXPECT_TRUE(std::isnan(m.conditions.auc[2]));
  EXPECT_TRUE(m.conditions.roc[2].fpr.empty());
  EXPECT_TRUE(std::isnan(m.labels.auc[20]));
}

TEST(Percentiles, NearestRank) {
  std::vector<double> v;
  for (int i = 1; i <= 20; ++i) v.push_back(i);
  EXPECT_EQ(detail::nearest_rank(v, 95), 19);  // rank ceil(0.95 * 20) = 19
  EXPECT_EQ(detail::nearest_rank(v, 50), 10);  // rank 10: the lower middle
  v.push_back(21);
  EXPECT_EQ(detail::nearest_rank(v, 95), 20);  // rank ceil(19.95) = 20
  EXPECT_EQ(detail::nearest_rank(v, 50), 11);
  EXPECT_EQ(detail::nearest_rank({7}, 95), 7);
  EXPECT_EQ(detail::nearest_rank({1, 2, 3, 4}, 50), 2);
  EXPECT_EQ(detail::nearest_rank({1, 2, 3, 4}, 100), 4);
  EXPECT_TRUE(std::isnan(detail::nearest_rank({}, 50)));
}

TEST(Bins, SeverityAndTurbulence) {
  EXPECT_EQ(severity_bin(0.0), 0);
  EXPECT_EQ(severity_bin(0.2499), 0);
  EXPECT_EQ(severity_bin(0.25), 1);
  EXPECT_EQ(severity_bin(0.5), 2);
  EXPECT_EQ(severity_bin(0.75), 3);
  EXPECT_EQ(severity_bin(1.0), 3);
  EXPECT_EQ(turbulence_level(0.0), kTurbulenceNone);
  EXPECT_EQ(turbulence_level(0.01), kTurbulenceLight);
  EXPECT_EQ(turbulence_level(7.69), kTurbulenceLight);
  EXPECT_EQ(turbulence_level(7.7), kTurbulenceModerate);
  EXPECT_EQ(turbulence_level(15.39), kTurbulenceModerate);
  EXPECT_EQ(turbulence_level(15.4), kTurbulenceSevere);
  EXPECT_EQ(turbulence_level(30), kTurbulenceSevere);
}

TEST(Inputs, RejectsBadOnes) {
  std::vector<WindowPrediction> w = {window(1, 0, 0, 0)};
  EXPECT_THROW(compute_metrics(w, {}, EvalOptions::uniform(-1)), std::invalid_argument);
  EXPECT_THROW(compute_metrics(w, {nominal_flight(1, 10, 0), nominal_flight(1, 10, 0)}, {}), std::invalid_argument);
  EXPECT_THROW(compute_metrics(w, {fault_flight(1, 10, kUndefined, 0.5, 10)}, {}), std::invalid_argument);
  EXPECT_THROW(compute_metrics(w, {fault_flight(1, 21, 1, 0.5, 10)}, {}), std::invalid_argument);
  w[0].truth = 21;
  EXPECT_THROW(compute_metrics(w, {}, {}), std::invalid_argument);
}

TEST(MetricsJson, ParsesWithEveryKey) {
  rotorguard::testing::TempDir dir;
  std::vector<WindowPrediction> w = confusion_windows();
  add_windows(w, 2, 0, 2000, 10, [](double t) { return t >= 1000 ? 10 : 0; },
              [](double t) { return t >= 1100 ? 10 : 0; });
  add_windows(w, 3, 0, 2000, 10, [](double) { return 0; }, [](double) { return 0; });
  const Metrics m = compute_metrics(w, {fault_flight(2, 10, 1.0, 0.6, 2.0), nominal_flight(3, 2.0, 0)}, {});
  const std::string path = dir.path("metrics.json");
  write_metrics_json(m, path);
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in);  // throws on bad JSON (a NaN would be)

  for (const char* key : {"accuracy_6", "accuracy_21", "per_class", "macro_avg", "confusion_6", "confusion_21",
                          "labels_6", "labels_21", "roc_auc", "roc_curves", "latency_ms", "detection_latency_ms",
                          "false_alarms_per_hour", "windows", "flights", "options"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["windows"], w.size());
  EXPECT_EQ(j["flights"], 2);
  EXPECT_EQ(j["options"]["hold_ms"]["failure"], 30.0);
  EXPECT_EQ(j["options"]["hold_ms"]["abrupt"], 100.0);
  EXPECT_EQ(j["options"]["hold_ms"]["stabilize"], 2000.0);
  EXPECT_EQ(j["options"]["hold_ms"]["loss signal"], 1000.0);
  EXPECT_GE(j["accuracy_6"].get<double>(), 0.0);
  EXPECT_LE(j["accuracy_21"].get<double>(), 1.0);
  EXPECT_EQ(j["labels_6"].size(), 6u);
  EXPECT_EQ(j["labels_21"].size(), 21u);
  EXPECT_EQ(j["labels_21"][10], "rotor 2 failure");
  ASSERT_EQ(j["confusion_21"].size(), 21u);
  EXPECT_EQ(j["confusion_21"][10][5], 2);
  EXPECT_EQ(j["confusion_6"].size(), 6u);
  EXPECT_EQ(j["confusion_6"][0].size(), 6u);
  for (const char* set : {"6", "21"}) {
    ASSERT_TRUE(j["per_class"].contains(set));
    EXPECT_EQ(j["per_class"][set].size(), std::string(set) == "6" ? 6u : 21u);
    for (const auto& [name, stats] : j["per_class"][set].items()) {
      for (const char* k : {"precision", "recall", "f1", "support"}) EXPECT_TRUE(stats.contains(k)) << name << k;
    }
    ASSERT_TRUE(j["roc_auc"].contains(set));
  }
  EXPECT_TRUE(j["per_class"]["21"]["rotor 2 failure"]["precision"].is_number());  // flight 2 predicts it
  EXPECT_TRUE(j["per_class"]["21"]["rotor 4 failure"]["precision"].is_null());
  EXPECT_TRUE(j["roc_auc"]["6"]["abrupt"].is_null());
  EXPECT_TRUE(j["roc_auc"]["6"]["hover"].is_number());
  for (const char* table : {"latency_ms", "detection_latency_ms"}) {
    for (const char* c : {"stabilize", "abrupt", "destabilize", "loss signal", "failure"}) {
      ASSERT_TRUE(j[table].contains(c)) << table << c;
      EXPECT_EQ(severity_floor_key(), "severity_at_least_0.30");
      for (const char* k : {"median", "p95", "missed", "n", "by_severity", "severity_at_least_0.30"}) {
        EXPECT_TRUE(j[table][c].contains(k)) << k;
      }
      for (const char* bin : {"0.00-0.25", "0.25-0.50", "0.50-0.75", "0.75-1.00"}) {
        EXPECT_TRUE(j[table][c]["by_severity"].contains(bin));
      }
    }
  }
  EXPECT_EQ(j["latency_ms"]["failure"]["median"], 100.0);
  EXPECT_EQ(j["latency_ms"]["failure"]["by_severity"]["0.50-0.75"]["n"], 1);
  EXPECT_TRUE(j["latency_ms"]["abrupt"]["median"].is_null());
  const auto& fa = j["false_alarms_per_hour"];
  for (const char* k : {"overall", "by_turbulence", "alarms", "hours", "pre_onset"}) EXPECT_TRUE(fa.contains(k)) << k;
  for (const char* level : {"none", "light", "moderate", "severe"}) EXPECT_TRUE(fa["by_turbulence"].contains(level));
  EXPECT_EQ(fa["overall"], 0.0);
  EXPECT_TRUE(fa["by_turbulence"]["light"].is_null());  // no flight-hours there
  EXPECT_NEAR(fa["hours"].get<double>(), 2.0 / 3600, 1e-12);
}

TEST(MetricsJson, UnwritablePathThrows) {
  EXPECT_THROW(write_metrics_json(compute_metrics({}, {}, {}), "/nonexistent-dir/metrics.json"), std::runtime_error);
}

}  // namespace
}  // namespace rotorguard::evaluate::testing
