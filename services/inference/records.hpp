// What the inference core says about a vehicle, in plain structs: the
// detection of one window and the fault status a vehicle owes (its debounced
// state, per motor). They mirror rotorguard/detection's and
// rotorguard/fault_status's samples (idl/Detection.idl, idl/FaultStatus.idl)
// field for field; the DDS adapter (inference_node.cpp) copies them into
// those, so that the core builds and is tested without DDS. Fixed-size: a
// copy allocates nothing.
#pragma once

#include <array>
#include <cstdint>

#include "dynamics/rotor_fault.hpp"

namespace rotorguard::inference {

using dynamics::FaultCondition;

// The debounced state, in the IDL's DetectionState order.
enum class DetectionState : std::uint8_t {
  kWarmingUp,  // fewer samples than the model's receptive field since the window (re)started
  kNominal,    // debounced: hover
  kAlarm,      // debounced: a fault held for its condition's hold time
  kGrounded,   // the arm gate holds alarms off (on the ground, or just after a take-off)
};

struct DetectionRecord {
  std::uint32_t vehicle_id = 0;
  std::uint64_t stamp_ns = 0;  // the newest IMU sample's
  std::uint64_t seq = 0;       // its seq
  FaultCondition condition = FaultCondition::kHover;  // the window's label: the most probable class
  std::uint8_t rotor = 0;                              // 1..4; 0 for hover
  std::uint8_t classes = 0;                            // how many of probabilities are used
  std::array<float, 21> probabilities{};               // in the model's class order
  float margin = 0;                                    // top probability minus the second
  DetectionState state = DetectionState::kWarmingUp;   // debounced
  FaultCondition alarm_condition = FaultCondition::kHover;  // while state is kAlarm: what was held
  std::uint8_t alarm_rotor = 0;
  std::uint64_t latency_ns = 0;                        // set by the adapter at publish
  std::array<FaultCondition, 4> rotor_conditions{};    // rotor 1..4's condition
  std::array<float, 4> rotor_effectiveness{};          // rotor 1..4's remaining effectiveness (NaN: unknown)
};

struct StatusRecord {
  std::uint32_t vehicle_id = 0;
  std::uint64_t timestamp = 0;  // [us] the IMU sample's clock as its source writes it
  std::uint64_t stamp_ns = 0;
  std::uint64_t seq = 0;
  std::uint16_t motor_failure_mask = 0;             // bit i: motor i+1 held faulty
  std::array<FaultCondition, 4> rotor_condition{};  // per motor: the alarm's condition on it
  std::array<float, 4> rotor_confidence{};          // per motor: the window's probability of a fault on it
  DetectionState state = DetectionState::kWarmingUp;
  FaultCondition alarm_condition = FaultCondition::kHover;
  std::uint8_t alarm_rotor = 0;
  bool changed = false;  // the debounced state changed with this sample (else: the periodic one)
};

}  // namespace rotorguard::inference
