#include "control/reaction.hpp"

#include <algorithm>
#include <cmath>

namespace rotorguard::control {

namespace {
constexpr int kStabilize = 1, kAbrupt = 2, kDestabilize = 3, kLossSignal = kLossSignalCondition, kFailure = kFailureCondition;

// Before any estimate: the loss the condition's severities centre on in the
// campaigns (an abrupt loss 30-70%, a ramping one reaching 20-60%, a signal
// lost a fifth of the time); the estimator refines it within a second.
double prior_effectiveness(int condition) noexcept {
  switch (condition) {
    case kAbrupt: return 0.5;
    case kStabilize: return 0.6;
    case kLossSignal: return 0.8;
    default: return 1.0;
  }
}
}  // namespace

const char* reaction_name(ReactionMode m) noexcept {
  switch (m) {
    case ReactionMode::kNone: return "none";
    case ReactionMode::kReallocate: return "reallocate";
    case ReactionMode::kRotorLost: return "rotor_lost";
    case ReactionMode::kGentle: return "gentle";
  }
  return "?";
}

Reaction reaction_for(const AlarmSummary& a, const Reaction& current, double own_estimate) noexcept {
  using S = AlarmSummary::State;
  // A lost rotor does not come back, and a vehicle spinning on three rotors
  // shows its IMU something no detector was trained on: what it says then is
  // no evidence. That reaction holds to touchdown.
  if (current.mode == ReactionMode::kRotorLost) return current;
  if (a.state == S::kNominal) return current.mode == ReactionMode::kGentle ? current : Reaction{};
  if (a.state != S::kAlarm || a.rotor < 1 || a.rotor > 4) return current;
  Reaction r;
  r.rotor = a.rotor;
  switch (a.condition) {
    case kFailure:
      r.mode = ReactionMode::kRotorLost;
      r.effectiveness = 0.0;
      return r;
    case kDestabilize:
      r.mode = ReactionMode::kGentle;
      return r;
    case kStabilize:
    case kAbrupt:
    case kLossSignal: {
      // Once landing (a damaged propeller), a weaker alarm does not stop the descent.
      if (current.lands()) return current;
      r.mode = ReactionMode::kReallocate;
      // The detection's estimate where it is one (a model with per-rotor
      // heads; 1 is only its "hover" for the label's other rotors), else the
      // controller's, else the condition's prior.
      const float given = a.rotor_effectiveness[std::size_t(a.rotor - 1)];
      double e = std::isfinite(given) && given < 1.0f ? double(given)
                 : std::isfinite(own_estimate)         ? own_estimate
                                                       : prior_effectiveness(a.condition);
      // A weak rotor is never taken for a lost one here: a failure is its own alarm.
      r.effectiveness = std::clamp(e, 0.15, 1.0);
      // The same rotor again with about the same estimate: no change (the
      // mixer is not rebuilt on every flicker of the estimate).
      if (current.mode == ReactionMode::kReallocate && current.rotor == r.rotor &&
          std::abs(current.effectiveness - r.effectiveness) < 0.1) {
        return current;
      }
      return r;
    }
    default:
      return current;
  }
}

bool names_weak_rotor(const AlarmSummary& a) noexcept {
  return a.state == AlarmSummary::State::kAlarm && a.rotor >= 1 && a.rotor <= 4 &&
         (a.condition == kStabilize || a.condition == kAbrupt || a.condition == kLossSignal);
}

std::uint64_t pack(const AlarmSummary& a) noexcept {
  std::uint64_t w = 1;  // bit 0: present
  w |= std::uint64_t(static_cast<std::uint8_t>(a.state) & 0x3) << 1;
  w |= std::uint64_t(a.condition & 0x7) << 3;
  w |= std::uint64_t(a.rotor & 0x7) << 6;
  for (std::size_t i = 0; i < 4; ++i) {
    const float e = a.rotor_effectiveness[i];
    // 12 bits each: 0..4094 for 0..1, 4095 for NaN.
    const std::uint64_t q = std::isfinite(e) ? std::uint64_t(std::lround(std::clamp(e, 0.0f, 1.0f) * 4094.0f)) : 4095u;
    w |= q << (9 + 12 * i);
  }
  return w;
}

AlarmSummary unpack(std::uint64_t w) noexcept {
  AlarmSummary a;
  if ((w & 1) == 0) return a;
  a.state = static_cast<AlarmSummary::State>((w >> 1) & 0x3);
  a.condition = int((w >> 3) & 0x7);
  a.rotor = int((w >> 6) & 0x7);
  for (std::size_t i = 0; i < 4; ++i) {
    const std::uint64_t q = (w >> (9 + 12 * i)) & 0xFFF;
    a.rotor_effectiveness[i] = q == 4095 ? std::nanf("") : float(double(q) / 4094.0);
  }
  return a;
}

}  // namespace rotorguard::control
