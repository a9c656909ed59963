#include "fault_injector/publication.hpp"

#include <fmt/format.h>

#include <limits>
#include <stdexcept>

namespace rotorguard::fault_injector {

namespace {
constexpr std::size_t kMaxEvents = std::numeric_limits<std::uint32_t>::max();
}

void check_publishable(const scenario::Scenario& s) {
  const auto too_many = [](const char* what, std::size_t n) {
    if (n > kMaxEvents) {
      throw std::invalid_argument(fmt::format("scenario has {} {}: more than an event id counts ({})", n, what, kMaxEvents));
    }
  };
  too_many("rotor faults", s.events.size());
  too_many("gain switches", s.gains.size());
  too_many("wind changes", s.winds.size());
  for (std::size_t i = 0; i < s.gains.size(); ++i) {
    if (s.gains[i].gains_yaml.empty()) {
      throw std::invalid_argument(fmt::format("gain switch {} (vehicle {}, '{}'): no gains file text to send", i,
                                              s.gains[i].vehicle_id, s.gains[i].name));
    }
  }
}

std::vector<Item> publication_order(const scenario::Scenario& s) {
  std::vector<Item> out;
  out.reserve(s.events.size() + s.gains.size() + s.winds.size() + 1);
  const auto add = [&out](Item::Kind kind, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) out.push_back({kind, static_cast<std::uint32_t>(i)});
  };
  add(Item::Kind::kFault, s.events.size());
  add(Item::Kind::kGain, s.gains.size());
  add(Item::Kind::kWind, s.winds.size());
  out.push_back({Item::Kind::kManifest, 0});
  return out;
}

Manifest manifest_of(const scenario::Scenario& s, std::uint32_t injector_id) {
  Manifest m;
  m.injector_id = injector_id;
  m.name = s.name;
  m.seed = s.seed;
  m.fault_events = static_cast<std::uint32_t>(s.events.size());
  m.gain_events = static_cast<std::uint32_t>(s.gains.size());
  m.wind_events = static_cast<std::uint32_t>(s.winds.size());
  return m;
}

std::string describe(const scenario::Scenario& s, const Item& item) {
  switch (item.kind) {
    case Item::Kind::kFault: {
      const auto& e = s.events.at(item.event_id);
      return fmt::format("fault event {} (vehicle {}: {} on rotor {}, severity {:.2f}, at t={:.3f}s{})", item.event_id,
                         e.vehicle_id, dynamics::condition_name(e.fault.condition), e.fault.rotor, e.fault.severity,
                         e.fault.onset_s, e.fault.duration_s > 0 ? fmt::format(" for {:.3f}s", e.fault.duration_s) : "");
    }
    case Item::Kind::kGain: {
      const auto& g = s.gains.at(item.event_id);
      return fmt::format("gain switch {} (vehicle {}: gains '{}' at t={:.3f}s)", item.event_id, g.vehicle_id, g.name,
                         g.at_s);
    }
    case Item::Kind::kWind: {
      const auto& w = s.winds.at(item.event_id);
      return fmt::format("wind change {} (vehicle {}: {:.1f} m/s at t={:.3f}s)", item.event_id, w.vehicle_id,
                         w.wind.speed, w.at_s);
    }
    case Item::Kind::kManifest:
      return fmt::format("the manifest of scenario '{}' ({} fault(s), {} gain switch(es), {} wind change(s))", s.name,
                         s.events.size(), s.gains.size(), s.winds.size());
  }
  return "?";
}

}  // namespace rotorguard::fault_injector
