// The JSON pieces metrics.json and the per-rotor figures (rotors.cpp) share
// (internal to rotorguard_evaluate_core).
#pragma once

#include <nlohmann/json.hpp>

#include "evaluate/metrics.hpp"

namespace rotorguard::evaluate::detail {

// A number, or null where it is undefined (NaN, infinite).
nlohmann::json number(double v);
// {median, p95, missed, detected, n}.
nlohmann::json latency_json(const LatencyStats& s);

}  // namespace rotorguard::evaluate::detail
