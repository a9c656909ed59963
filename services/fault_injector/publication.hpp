// The fault injector's rules, without DDS: what it writes and in which order.
// A scenario goes out as it is: every rotor fault (its event id: its index
// among the faults), every gain switch, every wind change, and last the
// manifest that counts them, so that whoever has the manifest and as many
// events as it lists has the whole scenario (the plant's ScenarioInbox waits
// for exactly that). The node (injector_node.hpp) converts each item to its
// sample and writes it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "scenario/scenario.hpp"

namespace rotorguard::fault_injector {

// What rotorguard/scenario carries.
struct Manifest {
  std::uint32_t injector_id = 0;
  std::string name;
  std::uint64_t seed = 0;
  std::uint32_t fault_events = 0, gain_events = 0, wind_events = 0;
};

// One sample to write: which kind, and its index among its kind (its event id).
struct Item {
  enum class Kind { kFault, kGain, kWind, kManifest };
  Kind kind = Kind::kManifest;
  std::uint32_t event_id = 0;
};

// Throws std::invalid_argument, naming the event, for a scenario that cannot
// be published as it is: more events of a kind than an event id counts, a
// gain switch without its file's text.
void check_publishable(const scenario::Scenario& s);

// Every item in the order written: faults, gain switches, wind changes, each
// by index, and the manifest last.
std::vector<Item> publication_order(const scenario::Scenario& s);

Manifest manifest_of(const scenario::Scenario& s, std::uint32_t injector_id);

// One line about an item, for the log and for the error of a failed write:
// "fault event 3 (vehicle 2: abrupt on rotor 3, severity 0.40, at t=10.000s)".
std::string describe(const scenario::Scenario& s, const Item& item);

}  // namespace rotorguard::fault_injector
