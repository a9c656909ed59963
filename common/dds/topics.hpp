// The one place where rotorguard's topic names are fixed. Every topic is
// "<prefix><stream>", the prefix "rotorguard/" by default (docs/architecture.md); plain DDS
// names, no ROS 2 mangling, so any DDS tool can subscribe. Another prefix
// (--topic-prefix, $ROTORGUARD_TOPIC_PREFIX) or another domain lets two fleets
// share a network without seeing each other's topics.
#pragma once

#include <regex>
#include <string>

namespace rotorguard::dds {

inline constexpr const char* kDefaultTopicPrefix = "rotorguard/";
inline constexpr const char* kTopicPrefixVariable = "ROTORGUARD_TOPIC_PREFIX";

namespace stream {
inline constexpr const char* kImu = "imu";                  // ImuSample, IMU rate
inline constexpr const char* kImuBatch = "imu/batch";       // ImuBatch, one per plant and step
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
inline constexpr const char* kFaultStatus = "fault_status";            // FaultStatus, on change and each 100 ms, latched
}  // namespace stream

// The prefix a participant uses when its options name none:
// $ROTORGUARD_TOPIC_PREFIX, else "rotorguard/". Throws std::invalid_argument
// naming the variable when it holds no valid prefix. Read each time: there is
// no process-wide prefix; each participant keeps its own (Participant::topic_prefix()).
std::string default_topic_prefix();
// `requested`, checked (std::invalid_argument naming `origin`), or
// default_topic_prefix() when it is empty.
std::string resolve_topic_prefix(const std::string& requested, const std::string& origin = "--topic-prefix");

// Empty for a valid prefix (1-200 letters, digits, '_', '-', '.' and '/',
// starting with a letter or digit), else what is wrong.
inline std::string topic_prefix_error(const std::string& prefix) {
  static const std::regex valid("[A-Za-z0-9][A-Za-z0-9_./-]{0,199}");
  if (std::regex_match(prefix, valid)) return {};
  return "'" + prefix + "' is not a topic prefix: 1-200 letters, digits, '_', '-', '.' and '/', starting with a "
         "letter or digit";
}

inline std::string topic_name(const std::string& prefix, const char* stream_name) { return prefix + stream_name; }

}  // namespace rotorguard::dds
