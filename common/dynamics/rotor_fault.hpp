// Physical rotor fault models (docs/architecture.md's taxonomy), acting inside the plant's
// dynamics. One RotorFault is one condition on one rotor over a time window:
//  - stabilize:   incipient loss of effectiveness, ramping linearly from 0 at onset
//                 to `severity` over `ramp_s` (e.g. 10-40% over seconds);
//  - abrupt:      a step loss of effectiveness of `severity` at onset (15-60%):
//                 a struck or chipped blade, so the propeller is also left
//                 unbalanced by `vibration_force` x severity at hover speed;
//  - destabilize: a damaged or unbalanced propeller: thrust and drag torque ripple
//                 of relative amplitude `severity` once per revolution, plus a
//                 rotating imbalance force (vibration) of `vibration_force` x
//                 severity at hover speed, growing with the square of rotor speed;
//  - loss_signal: the ESC input drops out for short random intervals: each control
//                 step the ESC either gets the command or sees none (motor winds
//                 down); a two-state Markov chain with mean drop-out `dropout_mean_s`
//                 and `severity` the long-run fraction of time without signal;
//  - failure:     complete loss of the rotor: no thrust, no drag torque.
// Effectiveness scales thrust and drag torque together (a smaller or damaged
// propeller loses both). Jumps (abrupt and failure onsets, every fault's end)
// are reported so the integrator re-initialises there and nowhere else.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "config/schema.hpp"

namespace rotorguard::dynamics {

enum class FaultCondition : std::uint8_t { kHover, kStabilize, kAbrupt, kDestabilize, kLossSignal, kFailure };

// docs/architecture.md's names: hover, stabilize, abrupt, destabilize, loss_signal, failure.
const char* condition_name(FaultCondition c) noexcept;
std::optional<FaultCondition> parse_condition(const std::string& name) noexcept;
// One of the 21 labels as the paper writes it: "hover", "rotor 2 failure",
// "rotor 3 loss signal", ...
std::string label_name(FaultCondition c, int rotor);

struct RotorFault {
  FaultCondition condition = FaultCondition::kHover;
  int rotor = 1;                  // 1..4, PX4 quad-X numbering
  double severity = 0.0;          // 0..1, meaning per condition (see above); failure ignores it
  double onset_s = 0.0;           // [s] simulation time
  double duration_s = 0.0;        // [s]; 0: until the end of the flight
  double ramp_s = 5.0;            // stabilize: time to reach severity [s]
  double vibration_force = 2.0;   // destabilize, abrupt: imbalance force at hover speed, per unit severity [N]
  double dropout_mean_s = 0.05;   // loss_signal: mean length of one drop-out [s]
  std::uint64_t seed = 1;         // loss_signal: drop-out draws

  bool active(double t) const noexcept { return t >= onset_s && (duration_s <= 0 || t < onset_s + duration_s); }
};

// Schema of one fault in YAML (scenarios, plant files):
//   {condition: abrupt, rotor: 3, severity: 0.4, onset: 10.0, duration: 0,
//    ramp: 5.0, vibration_force: 2.0, dropout_mean: 0.05, seed: 1}
config::Schema rotor_fault_schema();
// A validated node (of rotor_fault_schema()) as a RotorFault.
RotorFault rotor_fault_from(const YAML::Node& node);

// The ground-truth label of a sample: the condition active at its time.
// A sample's ground truth: the vehicle's label (its first active fault, the 21
// labels' one) and every rotor's own state, so that two faults at once can be
// said. A rotor's remaining effectiveness is the share of its nominal thrust
// it still gives on average: 1 nominal; 1 - the loss for stabilize (as it
// ramps) and abrupt; 1 - severity for loss_signal (the share of time with
// signal); 1 for destabilize (its thrust ripples about the nominal); 0 failure.
struct FaultLabel {
  FaultCondition condition = FaultCondition::kHover;
  int rotor = 0;  // 0 for hover
  double severity = 0.0;
  std::array<FaultCondition, 4> conditions{};  // rotor 1..4's
  std::array<double, 4> effectiveness{1.0, 1.0, 1.0, 1.0};
};
// The rotor's remaining effectiveness under a condition of that severity
// (stabilize: its loss so far), as FaultLabel says.
double remaining_effectiveness(FaultCondition c, double severity) noexcept;

// All faults of one vehicle. Faults may follow each other; at most one is active
// at a time per rotor (the first listed wins).
class FaultSchedule {
 public:
  FaultSchedule() = default;
  explicit FaultSchedule(std::vector<RotorFault> faults);

  bool empty() const noexcept { return faults_.empty(); }
  // Thrust and drag-torque effectiveness of rotor i (0-based) at t, in [0, 1].
  double effectiveness(int i, double t) const noexcept;
  // Destabilize on rotor i at t: ripple amplitude and vibration force per unit
  // (rotor speed / hover speed)^2 [N]; zeros when healthy.
  void imbalance(int i, double t, double& ripple, double& vibration) const noexcept;
  // Earliest time in (after, until] where the dynamics jump; nullopt if none.
  std::optional<double> next_jump(double after, double until) const noexcept;
  // loss_signal: advances rotor i's drop-out chain by one control step of dt
  // starting at t and tells whether the ESC input is lost for that step.
  bool signal_lost(int i, double t, double dt) noexcept;
  FaultLabel label(double t) const noexcept;
  const std::vector<RotorFault>& faults() const noexcept { return faults_; }

 private:
  const RotorFault* active_on(int i, double t) const noexcept;
  std::vector<RotorFault> faults_;
  std::array<bool, 4> dropped_{};
  std::array<std::mt19937_64, 4> rng_{};
};

}  // namespace rotorguard::dynamics
