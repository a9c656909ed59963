#include "scenario/scenario.hpp"

#include <fstream>
#include <sstream>

#include "config/fields.hpp"
#include "control/gains.hpp"

namespace rotorguard::scenario {

using config::Schema;

namespace {
// A scenario file's own default: its name is "scenario" unless it says.
Scenario file_defaults() {
  Scenario d;
  d.name = "scenario";
  return d;
}

const config::Fields<Scenario>& scenario_fields() {
  static const config::Fields<Scenario> f = [] {
    Schema event = Schema::Map("one timed fault")
                       .required("vehicle", Schema::Integer(0, 4294967295LL, "vehicle id"))
                       .required("fault", dynamics::rotor_fault_schema());
    Schema gains = Schema::Map("a gain switch")
                       .required("vehicle", Schema::Integer(0, 4294967295LL, "vehicle id"))
                       .required("at", Schema::Number("s", 0.0, 1e7, "simulation time of the switch"))
                       .required("file", Schema::Path(true, "gains YAML"));
    Schema wind = Schema::Map("a wind change")
                      .required("vehicle", Schema::Integer(0, 4294967295LL, "vehicle id"))
                      .required("at", Schema::Number("s", 0.0, 1e7, "simulation time of the change"))
                      .required("wind", dynamics::wind_schema());
    config::Fields<Scenario> b("fault scenario", file_defaults());
    b.bind("name", Schema::String("scenario name"), &Scenario::name);
    // The lists are read below: a gain switch loads its file.
    b.declare("events", Schema::List(event, 0, 100000, "timed faults"), YAML::Node(YAML::NodeType::Sequence));
    b.declare("gains", Schema::List(gains, 0, 100000, "controller gain switches"),
              YAML::Node(YAML::NodeType::Sequence));
    b.declare("winds", Schema::List(wind, 0, 100000, "wind changes"), YAML::Node(YAML::NodeType::Sequence));
    return b;
  }();
  return f;
}
}  // namespace

Schema scenario_schema() { return scenario_fields().schema(); }

GainSwitch gain_switch_from_file(std::uint32_t vehicle_id, double at_s, const std::string& file) {
  const control::ControllerGains parsed = control::load_gains(file);  // refuses a bad file here
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return {vehicle_id, at_s, parsed.name, text.str()};
}

Scenario load_scenario(const std::string& path) {
  const config::Document doc = config::load(path, scenario_schema());
  Scenario s = scenario_fields().load(doc);
  for (const YAML::Node& e : doc.root["events"]) {
    s.events.push_back({e["vehicle"].as<std::uint32_t>(), dynamics::rotor_fault_from(e["fault"])});
  }
  for (const YAML::Node& g : doc.root["gains"]) {
    s.gains.push_back(gain_switch_from_file(g["vehicle"].as<std::uint32_t>(), g["at"].as<double>(),
                                            g["file"].as<std::string>()));
  }
  for (const YAML::Node& w : doc.root["winds"]) {
    s.winds.push_back({w["vehicle"].as<std::uint32_t>(), w["at"].as<double>(), dynamics::wind_from(w["wind"])});
  }
  return s;
}

config::FileSchema scenario_file_schema() { return {"scenario", "config/scenarios/*.yaml", scenario_schema}; }

}  // namespace rotorguard::scenario
