#include "controller/controller_config.hpp"

#include "config/fields.hpp"
#include "dds/vehicle_set.hpp"

#include "util/app.hpp"

namespace rotorguard::controller {

using config::Schema;

namespace {

// The controller file's keys, bound to ControllerConfig's fields (their
// defaults); the vehicle and gains files and the missions are read by the loader.
const config::Fields<ControllerConfig>& controller_fields() {
  static const config::Fields<ControllerConfig> fields = [] {
    Schema per_vehicle = Schema::Map("a mission for one vehicle")
                             .required("id", Schema::Integer(0, 4294967295LL, "vehicle id"))
                             .required("mission", Schema::Any("mission (see control/mission.hpp)"))
                             .optional("vehicle", Schema::Path(true, "this vehicle's own vehicle YAML (a campaign's "
                                                                     "drawn vehicle), over the top-level one"));
    config::Fields<ControllerConfig> f("controller service");
    f.declare("vehicle", Schema::Path(true, "vehicle YAML the controller assumes (default: the shipped Iris)"));
    f.declare("gains", Schema::Path(true, "gains YAML (default: the shipped paper Table 1 set)"));
    f.bind("control_rate", Schema::Number("Hz", 10, 10000, "nominal control rate"), &ControllerConfig::control_rate_hz);
    f.bind("peer_timeout", Schema::Number("s", 0, 86400, "longest wait for a plant (0: forever)"),
           &ControllerConfig::peer_timeout_s);
    f.section("missions", "missions by vehicle");
    f.section("fault_reaction", "fault-tolerant control, switched by the live detection's debounced alarm");
    f.bind("fault_reaction.enabled",
           Schema::Bool("react to rotorguard/detection's alarms (re-allocate, fly on three rotors, land); off: "
                        "they are not read"),
           &ControllerConfig::fault_reaction);
    f.bind("fault_reaction.land_speed", Schema::Number("m/s", 0.1, 5, "descent of a reaction that lands"),
           &ControllerConfig::reaction_land_speed);
    f.bind("fault_reaction.vehicles",
           Schema::String("the vehicles that react: \"all\", or ids and ranges (\"1-40,45\"); the others fly on as "
                          "with the reaction off"),
           &ControllerConfig::reaction_vehicles, std::function<std::string(const std::string&)>([](const std::string& v) {
             try {
               (void)dds::VehicleSet::parse(v, "vehicle set");
               return std::string();
             } catch (const std::invalid_argument& e) {
               return std::string(e.what());
             }
           }));
    f.bind("fault_reaction.wait_for_detection",
           Schema::Bool("lockstep: before each step of a reacting vehicle wait for its detection stamped `lag` "
                        "before the state and act on that one (a deterministic run; needs the inference service "
                        "publishing every sample reliably)"),
           &ControllerConfig::reaction_wait);
    f.bind("fault_reaction.lag", Schema::Number("s", 0, 0.1, "wait_for_detection: how far behind the state the "
                                                              "detection acted on is (one control period lets a "
                                                              "commands model's sample have its command)"),
           &ControllerConfig::reaction_lag_s);
    f.declare("missions.default", Schema::Any("mission of every vehicle not listed"));
    f.bind("missions.waypoints_relative_to_start", Schema::Bool("shift waypoints by each vehicle's start"),
           &ControllerConfig::waypoints_relative_to_start);
    f.declare("missions.vehicles", Schema::List(per_vehicle, 0, 4096, "per-vehicle missions"));
    return f;
  }();
  return fields;
}

}  // namespace

Schema controller_schema() { return controller_fields().schema(); }

config::FileSchema controller_file_schema() {
  return {"controller file", "config/controller/*.yaml", controller_schema};
}

ControllerConfig load_controller_config(const std::string& path) {
  config::Document doc = config::load(path, controller_schema());
  const YAML::Node& r = doc.root;
  ControllerConfig c = controller_fields().load(doc);
  // Absent files default to the shipped ones, wherever this YAML lives.
  c.vehicle = dynamics::load_vehicle(r["vehicle"] ? r["vehicle"].as<std::string>()
                                                  : util::resolve_shipped("config/vehicles/iris.yaml"));
  c.gains = control::load_gains(r["gains"] ? r["gains"].as<std::string>()
                                           : util::resolve_shipped("config/gains/paper_table1.yaml"));
  const YAML::Node m = r["missions"];
  if (m["default"]) c.default_mission = control::parse_mission(m["default"], doc.file, "missions.default");
  if (m["vehicles"]) {
    for (std::size_t i = 0; i < m["vehicles"].size(); ++i) {
      const YAML::Node v = m["vehicles"][i];
      const auto id = v["id"].as<std::uint32_t>();
      const std::string key = "missions.vehicles[" + std::to_string(i) + "]";
      if (c.missions.count(id)) throw doc.error_at(v["id"], key + ".id", "vehicle " + std::to_string(id) + " listed twice");
      c.missions[id] = control::parse_mission(v["mission"], doc.file, key + ".mission");
      if (v["vehicle"]) c.vehicles[id] = dynamics::load_vehicle(v["vehicle"].as<std::string>());
    }
  }
  return c;
}

}  // namespace rotorguard::controller
