// How long a fault label must hold before it counts, per fault condition: the
// one table behind rotorguard-eval's detection latency and false alarms
// (tools/evaluate/metrics.hpp, "Holds") and rotorguard-inference's debounced
// state. 30 ms for failure, 100 ms for abrupt and destabilize; 1000 ms for
// loss_signal, whose single drop-out of 20-100 ms looks like a manoeuvre's
// dip of one motor; 2000 ms for stabilize, which ramps in over seconds: its
// first 2 s after onset are under 2% loss of effectiveness, and short
// stabilize calls on nominal flights were most of the false alarms a 1 s hold
// let through (the single-network TCN: 9.2 -> 3.1 per hour on the 2 h
// nominal set, no latency changed). A vehicle that lost a rotor falls and
// spins up while its alarm waits, and a fault-tolerant controller can save
// it only once alarmed: failure held 100 ms until 2026-12-25, when 30 ms
// (alarms 70 ms sooner) raised no false alarm either on 19.3 nominal hours
// (the Iris's nominal set seed 4247, 9.5 h, and the family's seed 4262,
// 9.8 h, family-commands-3.rgm; 10 ms none on the Iris's either), and in
// process an Iris with 0.3 kg on board that lost a front rotor at 10 m
// landed (1.4 m/s) where the alarm 110 ms late crashed it (2.3 m/s).
#pragma once

#include <array>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>


namespace rotorguard::labels {

// The fault conditions' names in options and config keys (COND=...,
// decision.min_fault_probability_for), index 0 = stabilize .. 4 = failure.
inline constexpr const char* kFaultConditionKeys[5] = {"stabilize", "abrupt", "destabilize", "loss_signal", "failure"};

// A fault condition's index in kFaultConditionKeys (0 = stabilize .. 4 =
// failure), -1 for a name that is none.
inline int fault_condition_index(std::string_view name) noexcept {
  for (int i = 0; i < 5; ++i)
    if (name == kFaultConditionKeys[i]) return i;
  return -1;
}

// Index 0 = stabilize (condition 1) .. 4 = failure (condition 5) [ms].
using HoldTable = std::array<double, 5>;
inline constexpr HoldTable kDefaultHoldMs{2000, 100, 100, 1000, 30};

// The label a window's probabilities name (p[0] hover, then the fault
// labels): their argmax (the lowest index on ties), except that a fault label
// holding less than min_fault_probability of the probability counts as
// hover. 0 is plain argmax. 0.5 asks a fault label to be more likely than
// every other label together: a window torn between faults, or between a
// fault and hover, stays hover, which is most of what a turbulent nominal
// flight shows a single-network model (the px4-250 model: README, "The
// models for autopilot streams"). The one rule behind rotorguard-eval's
// predicted labels and rotorguard-inference's detections; a model file
// carries its own (model::ModelFile::min_fault_probability).
inline int decide_label(const float* p, int n, double min_fault_probability) noexcept {
  int top = 0;
  for (int k = 1; k < n; ++k)
    if (p[k] > p[top]) top = k;
  return top != 0 && static_cast<double>(p[top]) < min_fault_probability ? 0 : top;
}

// Per fault condition (index 0 = stabilize .. 4 = failure): its own
// min_fault_probability, or negative for the common one. The px4-250 model
// asks loss of signal for 0.7: a heavy or badly tuned vehicle's motors
// saturate at 0 and 1, which at 250 Hz looks like drop-outs (README, "The
// models for autopilot streams").
using ConditionThresholds = std::array<double, 5>;
inline constexpr ConditionThresholds kNoConditionThresholds{-1, -1, -1, -1, -1};

// Per fault condition (index 0 = stabilize .. 4 = failure): a weight on the
// probability of each of its labels before the decision, hover's being 1: a
// prior shift. A network trained on a campaign's windows learns that
// campaign's proportions, and they are not a detector's costs: a failed
// rotor's vehicle crashes within 2 s, so a campaign holds a few windows of
// each failure against a whole flight of each loss of signal, and a
// network that sees a rotor's thrust gone calls it the loss of signal that
// most such windows were (4.4% of family-commands.rgm's failure windows; its
// failure latency p95 471 ms). A weight of 20 on failure makes a failure
// label win where it is more than a twentieth as likely as the label that
// would win. Each rotor's condition from the per-rotor heads is weighed
// alike (cnn::rotor_condition_of).
// Chosen on a model's validation flights; what they buy and cost: README,
// "The decision rule: a condition's weight".
using ConditionWeights = std::array<double, 5>;
inline constexpr ConditionWeights kNoConditionWeights{1, 1, 1, 1, 1};

// decide_label with a threshold per condition: the top label's condition's
// own where it has one (for_condition[c - 1] >= 0), else
// min_fault_probability. n is 21 (labels) or 6 (conditions: label k is
// condition k). With weights (a condition's on each of its labels, 1 for
// hover), the top label is the one of the largest weighted probability, and
// the threshold applies to its share of the weighted probabilities (its
// probability under the shifted prior); all weights 1 is the rule without.
inline int decide_label(const float* p, int n, double min_fault_probability, const ConditionThresholds& for_condition,
                        const ConditionWeights& weight = kNoConditionWeights) noexcept {
  const auto condition_of = [n](int k) { return n == 6 ? k : (k - 1) % 5 + 1; };
  const auto weighted = [&](int k) {
    return k == 0 ? static_cast<double>(p[0]) : weight[static_cast<std::size_t>(condition_of(k) - 1)] * p[k];
  };
  int top = 0;
  double best = weighted(0), sum = best;
  for (int k = 1; k < n; ++k) {
    const double w = weighted(k);
    sum += w;
    if (w > best) {
      best = w;
      top = k;
    }
  }
  if (top == 0) return 0;
  const double own = for_condition[static_cast<std::size_t>(condition_of(top) - 1)];
  // Unweighted, the share is the probability itself (not best / sum, which
  // a softmax's rounding would move by an ulp across a threshold).
  const bool unweighted = weight == kNoConditionWeights;
  const double share = unweighted ? static_cast<double>(p[top]) : sum > 0.0 ? best / sum : 0.0;
  return share < (own >= 0.0 ? own : min_fault_probability) ? 0 : top;
}

namespace detail {
// One "COND=V" with COND a fault condition's name and V a number in [0, max]:
// COND's index (0 = stabilize .. 4 = failure) and V; throws
// std::runtime_error naming `option`, the text and what was expected.
inline std::pair<std::size_t, double> condition_value(const std::string& kv, const std::string& option,
                                                      const char* value_name, double max, const char* max_text) {
  const auto eq = kv.find('=');
  const std::string name = kv.substr(0, eq);
  const int c = fault_condition_index(name);
  const std::string text = eq == std::string::npos ? "" : kv.substr(eq + 1);
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (eq == std::string::npos || c < 0 || text.empty() || *end != '\0' || !(v >= 0 && v <= max)) {
    throw std::runtime_error(option + " " + kv + ": expected COND=" + value_name +
                             " with COND one of stabilize, abrupt, destabilize, loss_signal, failure and " +
                             value_name + " in [0, " + max_text + "]");
  }
  return {static_cast<std::size_t>(c), v};
}
}  // namespace detail

// Applies one "COND=MS" (COND a fault condition's name, MS in [0, 1e6]) to
// `table`; throws std::runtime_error naming `option` and the text otherwise.
inline void set_hold(HoldTable& table, const std::string& kv, const std::string& option) {
  const auto [c, v] = detail::condition_value(kv, option, "MS", 1e6, "1e6");
  table[c] = v;
}

// Applies one "COND=W" (W in [0.001, 1000]) to `weights`; throws
// std::runtime_error naming `option` and the text otherwise.
inline void set_condition_weight(ConditionWeights& weights, const std::string& kv, const std::string& option) {
  const auto [c, v] = detail::condition_value(kv, option, "W", 1000, "1000");
  if (!(v >= 0.001)) throw std::runtime_error(option + " " + kv + ": expected W in [0.001, 1000]");
  weights[c] = v;
}

// Applies one "COND=P" (P in [0, 0.99]) to `table`; throws
// std::runtime_error naming `option` and the text otherwise.
inline void set_condition_threshold(ConditionThresholds& table, const std::string& kv, const std::string& option) {
  const auto [c, v] = detail::condition_value(kv, option, "P", 0.99, "0.99");
  table[c] = v;
}

// The flight phase a recorded event says (the events table's kind and
// detail): spawned with detail "landed" or "airborne" (where the flight
// starts), took_off (airborne), landed and crashed (on the ground); true for
// airborne, nullopt for an event that says nothing of it (an older
// recording's spawned without a detail, armed, message, ...).
inline std::optional<bool> phase_of_event(std::string_view kind, std::string_view detail) noexcept {
  if (kind == "spawned" && (detail == "landed" || detail == "airborne")) return detail == "airborne";
  if (kind == "took_off") return true;
  if (kind == "landed" || kind == "crashed") return false;
  return std::nullopt;
}

// When a detector may raise an alarm at all: in the air, from
// after_takeoff_ns after a take-off until the next landing, as the vehicle's
// flight phase says (rotorguard's took_off/landed vehicle events, PX4's land
// detector, an imported log's). On the ground an armed autopilot spins its
// motors up, and the seconds of a take-off (the ground's reaction going, the
// climb's first push) are what a model trained on one simulator's airframe
// has seen least of another's: on the RflyMAD PX4 logs every alarm before
// the rotor failure came from the 0.5 s before to 2.1 s after the land
// detector's take-off (README, "Flights rotorguard did not make"). A
// vehicle whose phase was never reported is armed (no land detector: the
// detector does not go blind), and one first heard of in the air is armed at
// once (it took off before anyone listened). The one rule behind
// rotorguard-inference's debounced state and rotorguard-eval's alarms.
class ArmGate {
 public:
  static constexpr double kDefaultAfterTakeoffMs = 3000;
  void configure(bool in_air_only, double after_takeoff_ms) noexcept {
    in_air_only_ = in_air_only;
    after_takeoff_ns_ = after_takeoff_ms <= 0 ? 0 : static_cast<std::uint64_t>(after_takeoff_ms * 1e6 + 0.5);
    reset();
  }
  void reset() noexcept {
    phase_ = kUnknown;
    armed_from_ns_ = 0;
  }
  // A phase report at stamp_ns (the IMU's clock): airborne or on the ground.
  // A repeated report changes nothing.
  void report(std::uint64_t stamp_ns, bool airborne) noexcept {
    if (!airborne) {
      phase_ = kLanded;
      return;
    }
    if (phase_ == kAirborne) return;
    armed_from_ns_ = phase_ == kLanded ? stamp_ns + after_takeoff_ns_ : stamp_ns;
    phase_ = kAirborne;
  }
  bool armed(std::uint64_t stamp_ns) const noexcept {
    if (!in_air_only_ || phase_ == kUnknown) return true;
    return phase_ == kAirborne && stamp_ns >= armed_from_ns_;
  }

 private:
  enum Phase : std::uint8_t { kUnknown, kLanded, kAirborne };
  bool in_air_only_ = true;
  std::uint64_t after_takeoff_ns_ = static_cast<std::uint64_t>(kDefaultAfterTakeoffMs * 1e6);
  Phase phase_ = kUnknown;
  std::uint64_t armed_from_ns_ = 0;
};

}  // namespace rotorguard::labels
