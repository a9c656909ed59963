#include "fault_injector/scenario.hpp"

namespace rotorguard::fault_injector {

using config::Schema;

Schema scenario_schema() {
  Schema event = Schema::Map("one timed fault")
                     .required("vehicle", Schema::Integer(0, 4294967295LL, "vehicle id"))
                     .required("fault", dynamics::rotor_fault_schema());
  return Schema::Map("fault scenario")
      .optional("name", Schema::String("scenario name"), YAML::Node("scenario"))
      .required("events", Schema::List(event, 0, 100000, "timed faults"));
}

Scenario load_scenario(const std::string& path) {
  const config::Document doc = config::load(path, scenario_schema());
  Scenario s;
  s.name = doc.root["name"].as<std::string>();
  for (const YAML::Node& e : doc.root["events"]) {
    s.events.push_back({e["vehicle"].as<std::uint32_t>(), dynamics::rotor_fault_from(e["fault"])});
  }
  return s;
}

}  // namespace rotorguard::fault_injector
