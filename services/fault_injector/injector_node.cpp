#include "fault_injector/injector_node.hpp"

#include <spdlog/spdlog.h>

#include <stdexcept>
#include <utility>

#include "dds/convert.hpp"

namespace rotorguard::fault_injector {

FaultInjectorNode::FaultInjectorNode(const dds::ParticipantOptions& options, scenario::Scenario scenario,
                                     std::uint32_t injector_id)
    : scenario_(std::move(scenario)), injector_id_(injector_id) {
  check_publishable(scenario_);
  participant_ = std::make_unique<dds::Participant>(options);
  faults_ = participant_->writer<rotorguard::FaultCommand>(dds::stream::kFaultCommand, dds::profile::kLatchedWriter);
  gains_ = participant_->writer<rotorguard::GainCommand>(dds::stream::kGainCommand, dds::profile::kLatchedWriter);
  winds_ = participant_->writer<rotorguard::WindCommand>(dds::stream::kWindCommand, dds::profile::kLatchedWriter);
  manifest_ = participant_->writer<rotorguard::ScenarioManifest>(dds::stream::kScenario, dds::profile::kLatchedWriter);
}

bool FaultInjectorNode::write(const Item& item) {
  const scenario::Scenario& s = scenario_;
  switch (item.kind) {
    case Item::Kind::kFault: {
      const auto& e = s.events[item.event_id];
      return faults_.write(dds::to_idl(e.fault, e.vehicle_id, item.event_id));
    }
    case Item::Kind::kGain: {
      const auto& g = s.gains[item.event_id];
      rotorguard::GainCommand c;
      c.vehicle_id(g.vehicle_id);
      c.event_id(item.event_id);
      c.at_ns(dds::to_ns(g.at_s));
      c.name(g.name);
      c.gains_yaml(g.gains_yaml);
      return gains_.write(c);
    }
    case Item::Kind::kWind: {
      const auto& w = s.winds[item.event_id];
      return winds_.write(dds::to_idl(w.wind, w.vehicle_id, item.event_id, w.at_s));
    }
    case Item::Kind::kManifest: {
      const Manifest m = manifest_of(s, injector_id_);
      rotorguard::ScenarioManifest sample;
      sample.injector_id(m.injector_id);
      sample.name(m.name);
      sample.seed(m.seed);
      sample.fault_events(m.fault_events);
      sample.gain_events(m.gain_events);
      sample.wind_events(m.wind_events);
      return manifest_.write(sample);
    }
  }
  return false;
}

void FaultInjectorNode::publish() {
  for (const Item& item : publication_order(scenario_)) {
    if (!write(item)) throw std::runtime_error("cannot publish " + describe(scenario_, item));
    if (item.kind != Item::Kind::kManifest) spdlog::debug("published {}", describe(scenario_, item));
  }
  spdlog::info("scenario '{}': {} fault(s), {} gain switch(es) and {} wind change(s) published; serving late "
               "joiners until stopped",
               scenario_.name, scenario_.events.size(), scenario_.gains.size(), scenario_.winds.size());
}

}  // namespace rotorguard::fault_injector
