// Every rotorguard topic's sample as one JSON object, for rotorguard-echo and
// anything else that prints samples: built with nlohmann::json, so strings are
// escaped (invalid UTF-8 replaced), a value that is not finite is null, and a
// line always parses. Enums are their numbers (the IDL's order); a float is
// written as the shortest decimal that reads back to the same float.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "dds/types.hpp"

namespace rotorguard::echo {

using Json = nlohmann::json;

Json to_json(const ImuSample& s);
Json to_json(const ImuBatch& s);
Json to_json(const GroundTruth& s);
Json to_json(const VehicleState& s);
Json to_json(const MotorCommand& s);
Json to_json(const VehicleEvent& s);
Json to_json(const Setpoint& s);
Json to_json(const Mission& s);
Json to_json(const FaultCommand& s);
Json to_json(const GainCommand& s);
Json to_json(const WindCommand& s);
Json to_json(const FlightInfo& s);
Json to_json(const Detection& s);
Json to_json(const InferenceHealth& s);
Json to_json(const FaultStatus& s);

// One line of JSON (no newline).
std::string dump_line(const Json& j);

}  // namespace rotorguard::echo
