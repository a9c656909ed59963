// The per-rotor figures (rotors.hpp) on hand-made windows, each against the
// value worked out by hand below.
#include "evaluate/rotors.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <vector>

namespace ev = rotorguard::evaluate;

namespace {

ev::WindowPrediction window(std::uint32_t flight, int ms) {
  ev::WindowPrediction w;
  w.flight = flight;
  w.stamp_ns = static_cast<std::uint64_t>(ms) * 1000000ull;
  return w;
}

}  // namespace

// One flight, rotor 2 abruptly at 0.6 of its thrust in all four windows.
// Rotor 2's estimates 0.5, 0.7, 0.6, 0.8: errors 0.1, 0.1, 0, 0.2, so MAE
// 0.4 / 4 = 0.1, bias (-0.1 + 0.1 + 0 + 0.2) / 4 = +0.05, p95 the 4th of 4
// sorted = 0.2; a loss of 0.4 is the bin 0.25-0.50. The nominal rotors say
// 1 but once 0.9: over all 16 rotor-windows (0.4 + 0.1) / 16 = 0.03125.
// Rotor 2 is called hover in the first window: its condition is right in 3
// of 4, every rotor's in 15 of 16.
TEST(RotorMetrics, SeverityErrorIsWorkedOutByHand) {
  std::vector<ev::WindowPrediction> windows;
  std::vector<ev::RotorWindow> rotors;
  const float estimate[4] = {0.5f, 0.7f, 0.6f, 0.8f};
  for (int k = 0; k < 4; ++k) {
    windows.push_back(window(7, 100 * k));
    ev::RotorWindow r;
    r.truth_condition = {0, 2, 0, 0};
    r.truth_effectiveness = {1, 0.6f, 1, 1};
    r.condition = {0, std::uint8_t(k == 0 ? 0 : 2), 0, 0};
    r.effectiveness = {1, estimate[k], k == 3 ? 0.9f : 1.0f, 1};
    rotors.push_back(r);
  }
  const ev::RotorMetrics m = ev::compute_rotor_metrics(windows, rotors, ev::EvalOptions::uniform(100), true);
  EXPECT_EQ(m.rotor_windows, 16u);
  EXPECT_DOUBLE_EQ(m.condition_accuracy, 15.0 / 16);
  EXPECT_DOUBLE_EQ(m.faulty_condition_accuracy, 0.75);
  EXPECT_EQ(m.faulty.n, 4u);
  EXPECT_NEAR(m.faulty.mae, 0.1, 1e-7);
  EXPECT_NEAR(m.faulty.bias, 0.05, 1e-7);
  EXPECT_NEAR(m.faulty.p95, 0.2, 1e-7);
  EXPECT_NEAR(m.all.mae, 0.03125, 1e-7);
  EXPECT_EQ(m.by_condition[2].n, 4u);
  EXPECT_NEAR(m.by_condition[2].mae, 0.1, 1e-7);
  EXPECT_EQ(m.by_condition[0].n, 12u);
  EXPECT_NEAR(m.by_condition[0].mae, 0.1 / 12, 1e-7);
  EXPECT_EQ(m.by_condition_and_loss[2][1].n, 4u);
  EXPECT_EQ(m.by_condition_and_loss[2][0].n, 0u);
  EXPECT_TRUE(std::isnan(m.by_condition_and_loss[2][0].mae));
  EXPECT_EQ(m.double_faults.flights, 0u);
  // A model without per-rotor heads estimates no effectiveness: no error figure.
  const ev::RotorMetrics none = ev::compute_rotor_metrics(windows, rotors, ev::EvalOptions::uniform(100), false);
  EXPECT_FALSE(none.estimated);
  EXPECT_EQ(none.faulty.n, 0u);
  EXPECT_TRUE(std::isnan(none.faulty.mae));
  EXPECT_DOUBLE_EQ(none.condition_accuracy, 15.0 / 16);
  const auto j = nlohmann::json::parse(ev::rotor_metrics_json(m));
  EXPECT_NEAR(j["effectiveness_error"]["faulty"]["mae"].get<double>(), 0.1, 1e-7);
  EXPECT_EQ(j["effectiveness_error"]["by_condition"]["abrupt"]["by_loss"]["0.25-0.50"]["n"].get<int>(), 4);
  EXPECT_TRUE(j["effectiveness_error"]["by_condition"]["abrupt"]["by_loss"]["0.00-0.25"]["mae"].is_null());
}

// A double fault: rotor 1 in stabilize from the start, rotor 3 failed from
// 200 ms on (hold 100 ms). Predictions from 200 ms: (abrupt, loss signal),
// (stabilize, failure), (stabilize, failure), (hover, failure), (stabilize,
// failure). Both rotors are named at 200 ms already and through 300 ms:
// latency 0. Every condition is right at 300 and 400 ms: said after 100 ms.
// Of the five two-fault windows three are fully right.
TEST(RotorMetrics, ADoubleFaultIsSaidWhenEveryRotorsConditionHolds) {
  std::vector<ev::WindowPrediction> windows;
  std::vector<ev::RotorWindow> rotors;
  const std::uint8_t r1[7] = {1, 1, 2, 1, 1, 0, 1}, r3[7] = {0, 0, 4, 5, 5, 5, 5};
  for (int k = 0; k < 7; ++k) {
    windows.push_back(window(8, 100 * k));
    ev::RotorWindow r;
    r.truth_condition = {1, 0, std::uint8_t(k >= 2 ? 5 : 0), 0};
    r.condition = {r1[k], 0, r3[k], 0};
    rotors.push_back(r);
  }
  // Another flight with one fault only: no double fault.
  windows.push_back(window(9, 0));
  ev::RotorWindow single;
  single.truth_condition = {0, 3, 0, 0};
  rotors.push_back(single);
  const ev::RotorMetrics m = ev::compute_rotor_metrics(windows, rotors, ev::EvalOptions::uniform(100), false);
  const ev::DoubleFaults& d = m.double_faults;
  EXPECT_EQ(d.flights, 1u);
  EXPECT_EQ(d.windows, 5u);
  EXPECT_DOUBLE_EQ(d.windows_right, 0.6);
  ASSERT_EQ(d.said.n, 1u);
  EXPECT_EQ(d.said.missed, 0u);
  EXPECT_DOUBLE_EQ(d.said.median_ms, 100.0);
  EXPECT_DOUBLE_EQ(d.named.median_ms, 0.0);
  // With a hold of 300 ms nothing is fully right for long enough: missed;
  // named holds from 200 to 400 ms but 500 ms names rotor 1 hover: missed too.
  const ev::RotorMetrics strict = ev::compute_rotor_metrics(windows, rotors, ev::EvalOptions::uniform(300), false);
  EXPECT_EQ(strict.double_faults.said.missed, 1u);
  EXPECT_EQ(strict.double_faults.named.missed, 1u);
  EXPECT_THROW(ev::compute_rotor_metrics(windows, {}, ev::EvalOptions::uniform(100), false), std::invalid_argument);
}
