#include "launch/launch_config.hpp"

#include "config/fields.hpp"

#include <map>
#include <regex>

#include "dds/topics.hpp"

namespace rotorguard::launch {

using config::Schema;

namespace {

// One service's keys, bound to ServiceConfig's fields (their defaults); its
// env is read by parse_service().
const config::Fields<ServiceConfig>& service_fields() {
  static const config::Fields<ServiceConfig> fields = [] {
    using S = ServiceConfig;
    config::Fields<S> f("one service (a process, or N copies of it)");
    f.bind_required("name", Schema::String("output prefix [name]; unique; letters, digits, _ and -"), &S::name);
    f.bind_required("exec", Schema::String("executable: bare name (next to rotorguard-launch, then PATH) or path"),
                    &S::exec);
    f.bind("args", Schema::List(Schema::String(), 0, 1024, "arguments"), &S::args);
    f.bind("ends_run", Schema::Bool("the run is over when every ends_run process exited 0"), &S::ends_run);
    f.bind("instances", Schema::Integer(1, 256, "copies, named name.0 .. name.N-1"), &S::instances);
    f.declare("env", Schema::Any("map of extra environment variables"), YAML::Node(YAML::NodeType::Map));
    f.bind("delay", Schema::Number("s", 0, 3600, "start delay after the run starts"), &S::delay_s);
    f.declare("delay_s", Schema::Number("s", 0, 3600, "the old name of delay, still read (not with delay)"));
    f.bind("log", Schema::String("output into this file (appended); {run_dir} is the run directory"), &S::log);
    f.bind("console", Schema::Bool("the launcher's terminal as is, unprefixed (a live display)"), &S::console);
    return f;
  }();
  return fields;
}

// The launch file's keys, bound to LaunchConfig's fields; the DDS settings
// and the services are read by load_launch_config().
const config::Fields<LaunchConfig>& launch_fields() {
  static const config::Fields<LaunchConfig> fields = [] {
    using L = LaunchConfig;
    Schema dds = Schema::Map("the run's DDS settings, given to every service as its environment");
    dds.optional("domain", Schema::Integer(0, 232, "DDS domain id ($ROTORGUARD_DOMAIN_ID)"))
        .optional("topic_prefix", Schema::String("prefix of every topic ($ROTORGUARD_TOPIC_PREFIX)"))
        .optional("profiles", Schema::String("Fast DDS XML profiles, e.g. config/dds/multi-host.xml "
                                             "($FASTRTPS_DEFAULT_PROFILES_FILE)"));
    config::Fields<L> f("rotorguard-launch file: the services of one run");
    f.bind_required("name", Schema::String("run name, used in the launcher's messages"), &L::name);
    f.bind("stop_timeout", Schema::Number("s", 0, 600, "SIGTERM -> wait -> SIGKILL"), &L::stop_timeout_s);
    f.declare("stop_timeout_s",
              Schema::Number("s", 0, 600, "the old name of stop_timeout, still read (not with stop_timeout)"));
    f.bind("run_dir",
           Schema::String("directory made at start ({time}: YYYYmmdd-HHMMSS); $ROTORGUARD_RUN_DIR replaces it; "
                          "{run_dir} in args, log, env"),
           &L::run_dir);
    f.declare("dds", dds);
    f.require("services", Schema::List(service_fields().schema(), 1, 256, "started in this order"));
    return f;
  }();
  return fields;
}

}  // namespace

config::Schema launch_schema() { return launch_fields().schema(); }

namespace {

const std::regex kServiceName("[A-Za-z0-9_-]+");
const std::regex kEnvName("[A-Za-z_][A-Za-z0-9_]*");

int line_of(const YAML::Node& n) { return n.Mark().is_null() ? 0 : n.Mark().line + 1; }

// A key renamed so that units stay in the schema, not the key: the old name
// is still read, alone, over the new one's default; both at once is an error
// that names the old one.
void renamed(const config::Document& doc, const YAML::Node& map, const std::string& prefix, const char* key,
             const char* old_key, double& value) {
  const std::string where = prefix.empty() ? old_key : prefix + "." + old_key;
  if (const YAML::Node old = map[old_key]) {
    if (!map[key].Mark().is_null()) throw doc.error_at(old, where, std::string("give ") + key + " alone (its new name)");
    value = old.as<double>();
  }
}

std::vector<std::pair<std::string, std::string>> parse_env(const config::Document& doc,
                                                           const YAML::Node& env, const std::string& key) {
  std::vector<std::pair<std::string, std::string>> out;
  if (env.IsNull()) return out;
  if (!env.IsMap()) throw doc.error_at(env, key, "expected a map of NAME: value, got a list or scalar");
  for (auto it = env.begin(); it != env.end(); ++it) {
    const std::string name = it->first.IsScalar() ? it->first.Scalar() : "";
    const std::string path = key + "." + name;
    if (!std::regex_match(name, kEnvName)) {
      throw doc.error_at(it->first, key, "'" + name + "' is not a valid environment variable name");
    }
    if (!it->second.IsScalar()) {
      throw doc.error_at(it->first, path, "expected a string, number or bool, got a list or map");
    }
    out.emplace_back(name, it->second.Scalar());
  }
  return out;
}

ServiceConfig parse_service(const config::Document& doc, const YAML::Node& node, const std::string& key) {
  ServiceConfig s = service_fields().load(node);
  if (!std::regex_match(s.name, kServiceName)) {
    throw doc.error_at(node["name"], key + ".name",
                       "'" + s.name + "' is not a valid service name (letters, digits, '_' and '-'; "
                       "'.' is reserved for instances)");
  }
  if (s.exec.empty()) throw doc.error_at(node["exec"], key + ".exec", "must not be empty");
  s.exec_origin = {doc.file, line_of(node["exec"]), key + ".exec"};
  s.env = parse_env(doc, node["env"], key + ".env");
  renamed(doc, node, key, "delay", "delay_s", s.delay_s);
  if (s.console && !s.log.empty()) {
    throw doc.error_at(node["console"], key + ".console", "a service writes either to the console or to its log");
  }
  return s;
}

// Instances are named name.0 ..: a service "plant" with 2 instances and one named
// "plant" cannot collide, since '.' is not allowed in names.
void check_unique(const config::Document& doc, const YAML::Node& services,
                  const std::vector<ServiceConfig>& parsed) {
  std::map<std::string, int> first_line;
  for (std::size_t i = 0; i < parsed.size(); ++i) {
    const YAML::Node name = services[i]["name"];
    auto [it, inserted] = first_line.emplace(parsed[i].name, line_of(name));
    if (!inserted) {
      throw doc.error_at(name, "services[" + std::to_string(i) + "].name",
                         "duplicate service name '" + parsed[i].name + "' (first at line " +
                             std::to_string(it->second) + ")");
    }
  }
}

}  // namespace

LaunchConfig load_launch_config(const std::string& path) {
  const config::Document doc = config::load(path, launch_schema());
  LaunchConfig cfg = launch_fields().load(doc.root);
  if (cfg.name.empty()) throw doc.error_at(doc.root["name"], "name", "must not be empty");
  renamed(doc, doc.root, "", "stop_timeout", "stop_timeout_s", cfg.stop_timeout_s);
  if (const YAML::Node dds = doc.root["dds"]) {
    if (dds["domain"]) cfg.env.emplace_back("ROTORGUARD_DOMAIN_ID", dds["domain"].Scalar());
    if (dds["topic_prefix"]) {
      const std::string prefix = dds["topic_prefix"].as<std::string>();
      const std::string error = rotorguard::dds::topic_prefix_error(prefix);
      if (!error.empty()) throw doc.error_at(dds["topic_prefix"], "dds.topic_prefix", error);
      cfg.env.emplace_back("ROTORGUARD_TOPIC_PREFIX", prefix);
    }
    if (dds["profiles"]) cfg.env.emplace_back("FASTRTPS_DEFAULT_PROFILES_FILE", dds["profiles"].as<std::string>());
  }
  const YAML::Node services = doc.root["services"];
  for (std::size_t i = 0; i < services.size(); ++i) {
    cfg.services.push_back(parse_service(doc, services[i], "services[" + std::to_string(i) + "]"));
  }
  check_unique(doc, services, cfg.services);
  return cfg;
}

config::FileSchema launch_file_schema() {
  return {"launch file", "config/demo.yaml, config/launch/*.yaml", launch_schema};
}

}  // namespace rotorguard::launch
