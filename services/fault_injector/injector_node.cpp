#include "fault_injector/injector_node.hpp"

#include <spdlog/spdlog.h>

#include <stdexcept>
#include <string>
#include <utility>

#include "dds/convert.hpp"

namespace rotorguard::fault_injector {

FaultInjectorNode::FaultInjectorNode(const dds::ParticipantOptions& options, scenario::Scenario scenario,
                                     std::uint32_t injector_id)
    : scenario_(std::move(scenario)), injector_id_(injector_id) {
  participant_ = std::make_unique<dds::Participant>(options);
  faults_ = participant_->writer<rotorguard::FaultCommand>(dds::stream::kFaultCommand, dds::profile::kLatchedWriter);
  gains_ = participant_->writer<rotorguard::GainCommand>(dds::stream::kGainCommand, dds::profile::kLatchedWriter);
  winds_ = participant_->writer<rotorguard::WindCommand>(dds::stream::kWindCommand, dds::profile::kLatchedWriter);
  manifest_ = participant_->writer<rotorguard::ScenarioManifest>(dds::stream::kScenario, dds::profile::kLatchedWriter);
}

void FaultInjectorNode::publish() {
  const scenario::Scenario& s = scenario_;
  for (std::uint32_t i = 0; i < s.events.size(); ++i) {
    const auto& e = s.events[i];
    if (!faults_.write(dds::to_idl(e.fault, e.vehicle_id, i))) {
      throw std::runtime_error("cannot publish fault event " + std::to_string(i));
    }
    spdlog::debug("vehicle {}: {} on rotor {} (severity {:.2f}) at t={:.3f}s{}", e.vehicle_id,
                  dynamics::condition_name(e.fault.condition), e.fault.rotor, e.fault.severity, e.fault.onset_s,
                  e.fault.duration_s > 0 ? fmt::format(" for {:.3f}s", e.fault.duration_s) : "");
  }
  for (std::uint32_t i = 0; i < s.gains.size(); ++i) {
    const auto& g = s.gains[i];
    rotorguard::GainCommand c;
    c.vehicle_id(g.vehicle_id);
    c.event_id(i);
    c.at_ns(dds::to_ns(g.at_s));
    c.name(g.name);
    c.gains_yaml(g.gains_yaml);
    if (!gains_.write(c)) throw std::runtime_error("cannot publish gain switch " + std::to_string(i));
    spdlog::debug("vehicle {}: gains '{}' at t={:.3f}s", g.vehicle_id, g.name, g.at_s);
  }
  for (std::uint32_t i = 0; i < s.winds.size(); ++i) {
    const auto& w = s.winds[i];
    if (!winds_.write(dds::to_idl(w.wind, w.vehicle_id, i, w.at_s))) {
      throw std::runtime_error("cannot publish wind change " + std::to_string(i));
    }
    spdlog::debug("vehicle {}: wind {:.1f} m/s at t={:.3f}s", w.vehicle_id, w.wind.speed, w.at_s);
  }
  rotorguard::ScenarioManifest m;
  m.injector_id(injector_id_);
  m.name(s.name);
  m.seed(s.seed);
  m.fault_events(static_cast<std::uint32_t>(s.events.size()));
  m.gain_events(static_cast<std::uint32_t>(s.gains.size()));
  m.wind_events(static_cast<std::uint32_t>(s.winds.size()));
  if (!manifest_.write(m)) throw std::runtime_error("cannot publish the scenario manifest");
  spdlog::info("scenario '{}': {} fault(s), {} gain switch(es) and {} wind change(s) published; serving late "
               "joiners until stopped",
               s.name, s.events.size(), s.gains.size(), s.winds.size());
}

}  // namespace rotorguard::fault_injector
