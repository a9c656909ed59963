// The IDL samples and the plain structs of the physics (common/dynamics), each
// conversion written once, both ways where both are used: the vehicle state
// (plant -> controller), a rotor fault and a wind change (fault injector ->
// plant), the flight phase, and simulation time in nanoseconds. The fill
// functions write into a sample the caller keeps, so that a publisher's
// per-step path allocates nothing.
#pragma once

#include <cmath>
#include <cstdint>

#include "dds/types.hpp"
#include "dynamics/rotor_fault.hpp"
#include "dynamics/state.hpp"
#include "dynamics/wind.hpp"

namespace rotorguard::dds {

// Simulation time: seconds to the samples' nanoseconds (rounded to the
// nearest; negative is 0) and back.
inline std::uint64_t to_ns(double s) noexcept { return s <= 0 ? 0 : static_cast<std::uint64_t>(std::llround(s * 1e9)); }
inline double to_s(std::uint64_t ns) noexcept { return static_cast<double>(ns) * 1e-9; }

rotorguard::FlightPhase to_idl(dynamics::Phase p) noexcept;
dynamics::Phase from_idl(rotorguard::FlightPhase p) noexcept;

// Everything of the state but vehicle_id and stamp_ns.
void fill(rotorguard::VehicleState& out, const dynamics::RigidBodyState& s) noexcept;
dynamics::RigidBodyState from_idl(const rotorguard::VehicleState& s);

rotorguard::FaultCommand to_idl(const dynamics::RotorFault& f, std::uint32_t vehicle_id, std::uint32_t event_id);
dynamics::RotorFault from_idl(const rotorguard::FaultCommand& c);

rotorguard::WindCommand to_idl(const dynamics::WindParams& w, std::uint32_t vehicle_id, std::uint32_t event_id,
                               double at_s);
dynamics::WindParams from_idl(const rotorguard::WindCommand& c);

}  // namespace rotorguard::dds
