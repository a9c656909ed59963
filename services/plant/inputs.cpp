#include "plant/inputs.hpp"

#include <fmt/format.h>

namespace rotorguard::plant {

bool ScenarioInbox::offer(const Fault& f, bool ours) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!seen_faults_.insert({f.vehicle_id, f.event_id}).second) return false;  // a repeat
  if (ours) faults_.push_back(f);
  return true;
}

bool ScenarioInbox::offer(const Wind& w, bool ours) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!seen_winds_.insert({w.vehicle_id, w.event_id}).second) return false;
  if (ours) winds_.push_back(w);
  return true;
}

void ScenarioInbox::set_manifest(Manifest m) {
  std::lock_guard<std::mutex> lock(mu_);
  manifest_ = std::move(m);
}

bool ScenarioInbox::complete() const {
  std::lock_guard<std::mutex> lock(mu_);
  return manifest_ && seen_faults_.size() >= manifest_->fault_events && seen_winds_.size() >= manifest_->wind_events;
}

std::string ScenarioInbox::progress() const {
  std::lock_guard<std::mutex> lock(mu_);
  if (!manifest_) return "no fault injector's manifest";
  return fmt::format("scenario '{}' incomplete: {} of {} fault and {} of {} wind events", manifest_->name, seen_faults_.size(),
                     manifest_->fault_events, seen_winds_.size(), manifest_->wind_events);
}

std::vector<ScenarioInbox::Fault> ScenarioInbox::take_faults() {
  std::vector<Fault> out;
  std::lock_guard<std::mutex> lock(mu_);
  out.swap(faults_);
  return out;
}

std::vector<ScenarioInbox::Wind> ScenarioInbox::take_due_winds(std::uint64_t now_ns) {
  std::vector<Wind> due;
  std::lock_guard<std::mutex> lock(mu_);
  for (auto it = winds_.begin(); it != winds_.end();) {
    if (it->at_ns > now_ns) {
      ++it;
      continue;
    }
    due.push_back(std::move(*it));
    it = winds_.erase(it);
  }
  return due;
}

std::string ScenarioInbox::refusal(const dynamics::RotorFault& f) {
  if (f.rotor < 1 || f.rotor > 4) return fmt::format("rotor {} is not 1-4", f.rotor);
  if (!(f.severity >= 0 && f.severity <= 1)) return fmt::format("severity {} is not in [0, 1]", f.severity);
  return {};
}

}  // namespace rotorguard::plant
