// How long a fault label must hold before it counts, per fault condition: the
// one table behind rotorguard-eval's detection latency and false alarms
// (tools/evaluate/metrics.hpp, "Holds") and rotorguard-inference's debounced
// state. 100 ms for abrupt, destabilize and failure; 1000 ms for loss_signal,
// whose single drop-out of 20-100 ms looks like a manoeuvre's dip of one
// motor; 2000 ms for stabilize, which ramps in over seconds: its first 2 s
// after onset are under 2% loss of effectiveness, and short stabilize calls
// on nominal flights were most of the false alarms a 1 s hold let through
// (the single-network TCN: 9.2 -> 3.1 per hour on the 2 h nominal set, no latency changed).
#pragma once

#include <array>
#include <cstdlib>
#include <stdexcept>
#include <string>


namespace rotorguard::dynamics {

// Index 0 = stabilize (condition 1) .. 4 = failure (condition 5) [ms].
using HoldTable = std::array<double, 5>;
inline constexpr HoldTable kDefaultHoldMs{2000, 100, 100, 1000, 100};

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

// Applies one "COND=MS" (COND a fault condition's name, MS in [0, 1e6]) to
// `table`; throws std::runtime_error naming `option` and the text otherwise.
inline void set_hold(HoldTable& table, const std::string& kv, const std::string& option) {
  static constexpr const char* kNames[5] = {"stabilize", "abrupt", "destabilize", "loss_signal", "failure"};
  const auto eq = kv.find('=');
  const std::string name = kv.substr(0, eq);
  int c = -1;
  for (int i = 0; i < 5; ++i)
    if (name == kNames[i]) c = i;
  const std::string ms = eq == std::string::npos ? "" : kv.substr(eq + 1);
  char* end = nullptr;
  const double v = std::strtod(ms.c_str(), &end);
  if (eq == std::string::npos || c < 0 || ms.empty() || *end != '\0' || !(v >= 0 && v <= 1e6)) {
    throw std::runtime_error(option + " " + kv +
                             ": expected COND=MS with COND one of stabilize, abrupt, destabilize, loss_signal, "
                             "failure and MS in [0, 1e6]");
  }
  table[static_cast<std::size_t>(c)] = v;
}

}  // namespace rotorguard::dynamics
