// The flights of a recording as survival counts them (evaluate/survival.hpp):
// each flight's first fault, its outcome, its tag's reaction=on|off and
// twin_of, and the times of its first live alarm, reaction and touchdown.
#pragma once

#include <string>
#include <vector>

#include "evaluate/survival.hpp"

namespace rotorguard::evaluate {

// Throws std::runtime_error naming the file when it cannot be read.
std::vector<SurvivalFlight> read_survival_flights(const std::string& recording);

}  // namespace rotorguard::evaluate
