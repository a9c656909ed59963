#include "dynamics/rotor_fault.hpp"

#include "config/fields.hpp"
#include "labels/labels.hpp"

#include <algorithm>
#include <cmath>

namespace rotorguard::dynamics {

namespace {
constexpr const char* kNames[] = {"hover", "stabilize", "abrupt", "destabilize", "loss_signal", "failure"};

// Uniform in [0, 1) from the top 53 bits: the same draws on every standard library.
double uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
}  // namespace

const char* condition_name(FaultCondition c) noexcept { return kNames[static_cast<int>(c)]; }

std::string label_name(FaultCondition c, int rotor) {
  return labels::label_name(labels::label_of(rotor, static_cast<int>(c)));
}

std::optional<FaultCondition> parse_condition(const std::string& name) noexcept {
  for (int i = 0; i < 6; ++i) {
    if (name == kNames[i]) return static_cast<FaultCondition>(i);
  }
  return std::nullopt;
}

namespace {
// A fault as a file gives it: 30% severe unless it says (a RotorFault made
// in code is nominal until given a severity).
RotorFault file_defaults() {
  RotorFault d;
  d.severity = 0.3;
  return d;
}

const config::Fields<RotorFault>& rotor_fault_fields() {
  using config::Schema;
  static const config::Fields<RotorFault> f = [] {
    config::Fields<RotorFault> b("one rotor fault (docs/architecture.md taxonomy)", file_defaults());
    b.choice_required("condition",
                      {{"stabilize", FaultCondition::kStabilize},
                       {"abrupt", FaultCondition::kAbrupt},
                       {"destabilize", FaultCondition::kDestabilize},
                       {"loss_signal", FaultCondition::kLossSignal},
                       {"failure", FaultCondition::kFailure}},
                      "fault condition", &RotorFault::condition);
    b.bind_required("rotor", Schema::Integer(1, 4, "rotor, PX4 quad-X numbering"), &RotorFault::rotor);
    b.bind("severity", Schema::Number("1", 0.0, 1.0, "lost effectiveness / ripple / drop-out fraction"),
           &RotorFault::severity);
    b.bind_required("onset", Schema::Number("s", 0.0, 1e7, "simulation time the fault starts"), &RotorFault::onset_s);
    b.bind("duration", Schema::Number("s", 0.0, 1e7, "how long it lasts; 0 = to the end"), &RotorFault::duration_s);
    b.bind("ramp", Schema::Number("s", 0.0, 1e4, "stabilize: time to reach the severity"), &RotorFault::ramp_s);
    b.bind("vibration_force",
           Schema::Number("N", 0.0, 100.0, "destabilize, abrupt: imbalance force at hover speed per unit severity"),
           &RotorFault::vibration_force);
    b.bind("dropout_mean", Schema::Number("s", 0.001, 10.0, "loss_signal: mean drop-out length"),
           &RotorFault::dropout_mean_s);
    b.bind("seed", Schema::Integer(0, 9007199254740991LL, "loss_signal: drop-out draws"), &RotorFault::seed);
    return b;
  }();
  return f;
}
}  // namespace

config::Schema rotor_fault_schema() { return rotor_fault_fields().schema(); }

RotorFault rotor_fault_from(const YAML::Node& n) { return rotor_fault_fields().load(n); }

FaultSchedule::FaultSchedule(std::vector<RotorFault> faults) : faults_(std::move(faults)) {
  for (int i = 0; i < 4; ++i) {
    std::uint64_t seed = 0x5EEDull + static_cast<std::uint64_t>(i);
    for (const RotorFault& f : faults_) {
      if (f.rotor == i + 1 && f.condition == FaultCondition::kLossSignal) seed = f.seed * 4 + static_cast<std::uint64_t>(i);
    }
    rng_[i].seed(seed);
  }
}

const RotorFault* FaultSchedule::active_on(int i, double t) const noexcept {
  for (const RotorFault& f : faults_) {
    if (f.rotor == i + 1 && f.condition != FaultCondition::kHover && f.active(t)) return &f;
  }
  return nullptr;
}

double FaultSchedule::effectiveness(int i, double t) const noexcept {
  const RotorFault* f = active_on(i, t);
  if (!f) return 1.0;
  switch (f->condition) {
    case FaultCondition::kStabilize: {
      const double progress = f->ramp_s > 0 ? std::min(1.0, (t - f->onset_s) / f->ramp_s) : 1.0;
      return 1.0 - f->severity * progress;
    }
    case FaultCondition::kAbrupt: return 1.0 - f->severity;
    case FaultCondition::kFailure: return 0.0;
    default: return 1.0;
  }
}

void FaultSchedule::imbalance(int i, double t, double& ripple, double& vibration) const noexcept {
  const RotorFault* f = active_on(i, t);
  if (f && f->condition == FaultCondition::kDestabilize) {
    ripple = f->severity;
    vibration = f->severity * f->vibration_force;
  } else if (f && f->condition == FaultCondition::kAbrupt) {
    // A blade struck or chipped: the lost part leaves the propeller unbalanced.
    ripple = 0.0;
    vibration = f->severity * f->vibration_force;
  } else {
    ripple = 0.0;
    vibration = 0.0;
  }
}

std::optional<double> FaultSchedule::next_jump(double after, double until) const noexcept {
  std::optional<double> best;
  auto consider = [&](double t) {
    if (t > after && t <= until && (!best || t < *best)) best = t;
  };
  for (const RotorFault& f : faults_) {
    if (f.condition == FaultCondition::kAbrupt || f.condition == FaultCondition::kFailure ||
        f.condition == FaultCondition::kDestabilize) {
      consider(f.onset_s);
    }
    if (f.duration_s > 0) consider(f.onset_s + f.duration_s);
  }
  return best;
}

bool FaultSchedule::signal_lost(int i, double t, double dt) noexcept {
  const RotorFault* f = active_on(i, t);
  if (!f || f->condition != FaultCondition::kLossSignal) {
    dropped_[i] = false;
    return false;
  }
  // Two-state chain per step: leave a drop-out with p = dt / mean; enter one with
  // p chosen so that the stationary fraction of lost steps is the severity.
  const double duty = std::clamp(f->severity, 0.0, 0.95);
  const double p_end = std::min(1.0, dt / std::max(f->dropout_mean_s, dt));
  const double p_start = std::min(1.0, p_end * duty / (1.0 - duty));
  const double u = uniform(rng_[i]);
  dropped_[i] = dropped_[i] ? u >= p_end : u < p_start;
  return dropped_[i];
}

double remaining_effectiveness(FaultCondition c, double severity) noexcept {
  switch (c) {
    case FaultCondition::kHover:
    case FaultCondition::kDestabilize: return 1.0;
    case FaultCondition::kFailure: return 0.0;
    default: return std::clamp(1.0 - severity, 0.0, 1.0);
  }
}

FaultLabel FaultSchedule::label(double t) const noexcept {
  FaultLabel l;
  for (const RotorFault& f : faults_) {
    if (f.condition != FaultCondition::kHover && f.active(t)) {
      l.condition = f.condition;
      l.rotor = f.rotor;
      l.severity = f.condition == FaultCondition::kFailure ? 1.0 : f.severity;
      break;
    }
  }
  for (int i = 0; i < 4; ++i) {
    const RotorFault* f = active_on(i, t);
    if (!f) continue;
    l.conditions[std::size_t(i)] = f->condition;
    l.effectiveness[std::size_t(i)] =
        f->condition == FaultCondition::kStabilize ? effectiveness(i, t) : remaining_effectiveness(f->condition, f->severity);
  }
  return l;
}

}  // namespace rotorguard::dynamics
