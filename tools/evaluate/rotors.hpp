// Per-rotor figures of rotorguard-eval: how well a model says each rotor's own
// condition and remaining effectiveness (its per-rotor heads, cnn/heads.hpp),
// and whether it says two faults at once.
//
// Definitions:
//
//  - A rotor-window: one rotor of one evaluated window; its truth is the
//    recording's per-rotor ground truth at the window's newest sample (the
//    rotor's condition, and its remaining effectiveness e: the share of its
//    nominal thrust it still gives), its estimate the model's at that window.
//
//  - Severity error of a rotor-window: |estimated e - true e|. Its mean (MAE),
//    its mean signed value (bias: > 0 when the model thinks the rotor stronger
//    than it is) and its nearest-rank 95th percentile, over:
//      - every rotor-window ("all");
//      - the rotor-windows whose rotor is not nominal ("faulty": the floor's
//        figure, since a model that always says 1 is right on the nominal ones);
//      - per true condition of the rotor ("nominal" for condition 0);
//      - per condition and bin of the true loss 1 - e (metrics.hpp's severity
//        bins: [0, 0.25), [0.25, 0.5), [0.5, 0.75), [0.75, 1]).
//    Undefined (null) without such rotor-windows, or when the model does not
//    estimate effectiveness (no per-rotor heads).
//
//  - Rotor condition accuracy: the share of rotor-windows whose predicted
//    condition is the true one (all; and on faulty rotors). Without per-rotor
//    heads the prediction is the window's label's: its rotor in its
//    condition, the others nominal (as rotorguard-inference publishes it).
//
//  - Double fault: a flight with a window whose truth has two or more rotors
//    not nominal. From the first such window on (both faults active), it is
//    said at the first window whose predicted rotor conditions all equal the
//    truth's and stay so for the hold of the later fault's condition
//    (metrics.hpp's "Holds"); latency = that window's stamp minus the first
//    both-active window's. "Named": the weaker rule, both faulty rotors
//    predicted not nominal (their conditions aside). Missed: never, before the
//    flight's data end. Windows with two or more faulty rotors also give the
//    share whose four predicted rotor conditions are all right.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "evaluate/metrics.hpp"

namespace rotorguard::evaluate {

struct SeverityError {
  std::uint64_t n = 0;
  double mae = kUndefined, bias = kUndefined, p95 = kUndefined;
};

struct DoubleFaults {
  std::size_t flights = 0;            // flights with two faulty rotors at once
  LatencyStats said;                  // all rotor conditions right, held
  LatencyStats named;                 // both faulty rotors called faulty, held
  std::uint64_t windows = 0;          // windows with two or more faulty rotors
  double windows_right = kUndefined;  // share of them with all four rotor conditions right
};

struct RotorMetrics {
  bool estimated = false;             // the model estimates effectiveness (per-rotor heads)
  std::uint64_t rotor_windows = 0;
  double condition_accuracy = kUndefined, faulty_condition_accuracy = kUndefined;
  SeverityError all, faulty;
  std::array<SeverityError, kConditions> by_condition;
  std::array<std::array<SeverityError, kSeverityBins>, kConditions> by_condition_and_loss;
  DoubleFaults double_faults;
};

// The true and the estimated per-rotor state of each window (in the order of
// `windows`, each flight's in time order), and the hold per fault condition.
struct RotorWindow {
  std::array<std::uint8_t, 4> truth_condition{};
  std::array<float, 4> truth_effectiveness{1, 1, 1, 1};
  std::array<std::uint8_t, 4> condition{};
  std::array<float, 4> effectiveness{};  // NaN where not estimated
};

// Throws std::invalid_argument when the two vectors differ in length or a
// condition is outside 0..5.
RotorMetrics compute_rotor_metrics(const std::vector<WindowPrediction>& windows, const std::vector<RotorWindow>& rotors,
                                   const EvalOptions& options, bool estimated);

// The "rotors" object of metrics.json.
std::string rotor_metrics_json(const RotorMetrics& m);
// Adds it to the metrics.json at `path` (write_metrics_json's); throws
// std::runtime_error naming the file when it cannot be read or written.
void add_rotor_metrics_json(const RotorMetrics& m, const std::string& path);
// The report's section (an <h2> and its tables).
std::string rotor_metrics_html(const RotorMetrics& m);
// A few lines for the terminal.
std::string rotor_metrics_text(const RotorMetrics& m);

}  // namespace rotorguard::evaluate
