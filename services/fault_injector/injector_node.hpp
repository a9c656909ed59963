// rotorguard-fault-injector's DDS side: publishes a scenario (common/scenario)
// in the order publication.hpp says, on latched topics (reliable,
// transient-local), so that a plant or controller that joins later still gets
// all of it: each rotor fault on rotorguard/fault_command, each gain switch on
// rotorguard/gain_command, each wind change on rotorguard/wind_command, and
// last the manifest on rotorguard/scenario.
#pragma once

#include <cstdint>
#include <memory>

#include "dds/participant.hpp"
#include "dds/types.hpp"
#include "fault_injector/publication.hpp"
#include "scenario/scenario.hpp"

namespace rotorguard::fault_injector {

class FaultInjectorNode {
 public:
  // `injector_id`: the manifest's, this process's id by default. Throws
  // std::invalid_argument for a scenario that cannot be published
  // (check_publishable), before any DDS entity is made.
  FaultInjectorNode(const dds::ParticipantOptions& options, scenario::Scenario scenario, std::uint32_t injector_id);

  // Writes the whole scenario, the manifest last; throws naming the event a
  // write failed on. The samples stay with their writers for late joiners
  // for as long as this node lives.
  void publish();

  const scenario::Scenario& scenario() const noexcept { return scenario_; }

 private:
  bool write(const Item& item);  // false: the writer refused it

  scenario::Scenario scenario_;
  std::uint32_t injector_id_;
  std::unique_ptr<dds::Participant> participant_;
  dds::Writer<rotorguard::FaultCommand> faults_;
  dds::Writer<rotorguard::GainCommand> gains_;
  dds::Writer<rotorguard::WindCommand> winds_;
  dds::Writer<rotorguard::ScenarioManifest> manifest_;
};

}  // namespace rotorguard::fault_injector
