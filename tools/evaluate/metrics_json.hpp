// The JSON pieces metrics.json, the per-rotor figures (rotors.cpp) and survival (survival.cpp) share
// (internal to rotorguard_evaluate_core).
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "evaluate/metrics.hpp"

namespace rotorguard::evaluate::detail {

// A number, or null where it is undefined (NaN, infinite).
nlohmann::json number(double v);
// {median, p95, missed, detected, n}.
nlohmann::json latency_json(const LatencyStats& s);
// Sets `key` of the metrics.json at `path` to `value` (rewritten through a
// temporary file); throws std::runtime_error naming the file.
void add_to_metrics_json(const std::string& path, const std::string& key, const nlohmann::json& value);

}  // namespace rotorguard::evaluate::detail
