// The label sets live in common/labels/labels.hpp; the evaluation names them
// in its own namespace.
#pragma once

#include "labels/labels.hpp"

namespace rotorguard::evaluate {
using namespace rotorguard::labels;
}  // namespace rotorguard::evaluate
