// Fault-tolerant control: what the controller does about a detected rotor
// fault, decided from the live detection's debounced alarm (never from the
// ground truth). Plain structs, no DDS.
//
//   alarm                          reaction
//   stabilize, abrupt, loss_signal kReallocate: the mixer re-allocates around
//                                  the weak rotor (B diag(e), control/mixer.hpp),
//                                  its effectiveness the detection's estimate
//                                  where the model gives one, then the
//                                  controller's own (EffectivenessEstimator);
//                                  the mission goes on
//   failure                        kRotorLost: three rotors for roll, pitch and
//                                  thrust, yaw given up (the vehicle spins), the
//                                  thrust axis held by the reduced-attitude loop
//                                  with the spin's gyroscopic torque fed
//                                  forward; a descent where it is and touchdown
//   destabilize                    kGentle: the attitude and rate loops at a
//                                  lower bandwidth (a damaged propeller shakes
//                                  less), tilt limited; a descent and touchdown
//   nominal (the alarm released)   kNone: back to normal
//
// Every mode is safe to enter on a healthy vehicle (a false alarm costs the
// mission, not the vehicle). A release returns a re-allocation to normal; a
// reaction that lands holds to touchdown: a rotor lost does not come back,
// and the IMU of a vehicle spinning on three rotors is nothing a detector has
// seen, so what it says then is no evidence. A failure alarm escalates any
// other reaction; a weaker alarm never stops a descent.
#pragma once

#include <array>
#include <cstdint>

namespace rotorguard::control {

enum class ReactionMode : std::uint8_t { kNone, kReallocate, kRotorLost, kGentle };

const char* reaction_name(ReactionMode m) noexcept;  // "none", "reallocate", "rotor_lost", "gentle"

struct Reaction {
  ReactionMode mode = ReactionMode::kNone;
  int rotor = 0;               // 1..4 (0 with kNone)
  double effectiveness = 1.0;  // the rotor's remaining effectiveness, 0..1 (kReallocate)
  bool lands() const noexcept { return mode == ReactionMode::kRotorLost || mode == ReactionMode::kGentle; }
  bool operator==(const Reaction& o) const noexcept {
    return mode == o.mode && rotor == o.rotor && effectiveness == o.effectiveness;
  }
  bool operator!=(const Reaction& o) const noexcept { return !(*this == o); }
};

// The debounced part of one detection (rotorguard/detection), as the
// controller needs it. Conditions in the taxonomy's order: 0 hover,
// 1 stabilize, 2 abrupt, 3 destabilize, 4 loss_signal, 5 failure.
struct AlarmSummary {
  enum class State : std::uint8_t { kWarmingUp, kNominal, kAlarm, kGrounded };
  State state = State::kWarmingUp;
  int condition = 0;  // the alarm's, while kAlarm
  int rotor = 0;      // 1..4, 0: none named
  std::array<float, 4> rotor_effectiveness{};  // NaN: the model does not say
};

// The reaction a detection asks for, given the one in force. Warming up and
// grounded keep the current reaction (no news); an alarm that names no rotor
// (a model of the 6 conditions) keeps it too: there is nothing to act on.
// `own_estimate`: the controller's estimate of the alarm rotor's
// effectiveness (NaN: none yet), used where the detection gives none.
Reaction reaction_for(const AlarmSummary& alarm, const Reaction& current, double own_estimate) noexcept;
// The taxonomy's loss-of-signal condition, as AlarmSummary::condition says it.
inline constexpr int kLossSignalCondition = 4;
inline constexpr int kFailureCondition = 5;
// Whether an alarm names a rotor that is weak, not lost or damaged
// (stabilize, abrupt, loss of signal: a re-allocation).
bool names_weak_rotor(const AlarmSummary& alarm) noexcept;

// An alarm packed into one 64-bit word, so that a DDS listener can hand it
// to the control thread through a std::atomic without a lock; 0 is "none".
std::uint64_t pack(const AlarmSummary& a) noexcept;
AlarmSummary unpack(std::uint64_t word) noexcept;

}  // namespace rotorguard::control
