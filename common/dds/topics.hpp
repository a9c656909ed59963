// The one place where rotorguard's topic names are fixed. Every topic is
// "<prefix><stream>" with the prefix "rotorguard/" (DESIGN.md); plain DDS names, no
// ROS 2 mangling, so any DDS tool can subscribe.
#pragma once

#include <string>

namespace rotorguard::dds {

inline constexpr const char* kTopicPrefix = "rotorguard/";

namespace stream {
inline constexpr const char* kImu = "imu";                  // ImuSample, IMU rate
inline constexpr const char* kGroundTruth = "ground_truth";  // GroundTruth, one per IMU sample
inline constexpr const char* kState = "state";              // VehicleState, control rate
inline constexpr const char* kMotorCommand = "motor_command";  // MotorCommand, control rate
inline constexpr const char* kSetpoint = "setpoint";        // Setpoint, on change
inline constexpr const char* kMission = "mission";          // Mission, latched
inline constexpr const char* kVehicleEvent = "vehicle_event";  // VehicleEvent, latched
inline constexpr const char* kFaultCommand = "fault_command";  // FaultCommand, latched
inline constexpr const char* kGainCommand = "gain_command";    // GainCommand, latched
inline constexpr const char* kWindCommand = "wind_command";    // WindCommand, latched
inline constexpr const char* kScenario = "scenario";            // ScenarioManifest, latched
inline constexpr const char* kRecordStep = "record/step";       // RecordBatch, one per plant and step, keep-all
inline constexpr const char* kRecordFlight = "record/flight";   // FlightInfo, latched
inline constexpr const char* kStateBatch = "control/state_batch";      // StateBatch, one per plant and step
inline constexpr const char* kCommandBatch = "control/command_batch";  // CommandBatch, answers a StateBatch
inline constexpr const char* kDetection = "detection";                 // Detection, one per IMU sample (or stride)
inline constexpr const char* kInferenceHealth = "inference_health";    // InferenceHealth, about 1 Hz, latched
}  // namespace stream

inline std::string topic_name(const char* stream_name) { return std::string(kTopicPrefix) + stream_name; }

}  // namespace rotorguard::dds
