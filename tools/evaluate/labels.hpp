// The label sets live in common/dynamics/labels.hpp; the evaluation names them
// in its own namespace.
#pragma once

#include "dynamics/labels.hpp"

namespace rotorguard::evaluate {
using namespace rotorguard::labels;
}  // namespace rotorguard::evaluate
