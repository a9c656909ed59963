#include "fault_injector/scenario.hpp"

#include <fstream>
#include <sstream>

#include "control/gains.hpp"

namespace rotorguard::fault_injector {

using config::Schema;

Schema scenario_schema() {
  Schema event = Schema::Map("one timed fault")
                     .required("vehicle", Schema::Integer(0, 4294967295LL, "vehicle id"))
                     .required("fault", dynamics::rotor_fault_schema());
  Schema gains = Schema::Map("a gain switch")
                     .required("vehicle", Schema::Integer(0, 4294967295LL, "vehicle id"))
                     .required("at", Schema::Number("s", 0.0, 1e7, "simulation time of the switch"))
                     .required("file", Schema::Path(true, "gains YAML"));
  return Schema::Map("fault scenario")
      .optional("name", Schema::String("scenario name"), YAML::Node("scenario"))
      .optional("events", Schema::List(event, 0, 100000, "timed faults"), YAML::Node(YAML::NodeType::Sequence))
      .optional("gains", Schema::List(gains, 0, 100000, "controller gain switches"), YAML::Node(YAML::NodeType::Sequence));
}

Scenario load_scenario(const std::string& path) {
  const config::Document doc = config::load(path, scenario_schema());
  Scenario s;
  s.name = doc.root["name"].as<std::string>();
  for (const YAML::Node& e : doc.root["events"]) {
    s.events.push_back({e["vehicle"].as<std::uint32_t>(), dynamics::rotor_fault_from(e["fault"])});
  }
  for (const YAML::Node& g : doc.root["gains"]) {
    const std::string file = g["file"].as<std::string>();
    const control::ControllerGains parsed = control::load_gains(file);  // refuses a bad file here
    std::ifstream in(file);
    std::stringstream text;
    text << in.rdbuf();
    s.gains.push_back({g["vehicle"].as<std::uint32_t>(), g["at"].as<double>(), parsed.name, text.str()});
  }
  return s;
}

}  // namespace rotorguard::fault_injector
