#include "campaign/campaign_files.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

namespace rotorguard::campaign {

std::vector<PlantGroup> group_flights(const std::vector<scenario::FlightPlan>& flights,
                                      std::size_t vehicles_per_plant) {
  std::vector<PlantGroup> groups;
  for (std::size_t i = 0; i < flights.size(); ++i) {
    if (i % vehicles_per_plant == 0) groups.push_back({static_cast<std::uint32_t>(groups.size() + 1), {}});
    groups.back().flights.push_back(flights[i]);
  }
  return groups;
}

namespace {
YAML::Node vec3(const Eigen::Vector3d& v) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (int i = 0; i < 3; ++i) n.push_back(v[i] + 0.0);
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}

std::string emit(const YAML::Node& root, const std::string& comment) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::Comment(comment) << YAML::Newline << root;
  return std::string(out.c_str()) + "\n";
}
}  // namespace

std::string reacting_vehicles(const std::vector<scenario::FlightPlan>& flights) {
  std::vector<std::uint32_t> ids;
  for (const auto& f : flights)
    if (f.reacts) ids.push_back(f.vehicle_id);
  std::sort(ids.begin(), ids.end());
  std::string text;
  for (std::size_t i = 0; i < ids.size();) {
    std::size_t j = i;
    while (j + 1 < ids.size() && ids[j + 1] == ids[j] + 1) ++j;
    text += (text.empty() ? "" : ",") + std::to_string(ids[i]) + (j > i ? "-" + std::to_string(ids[j]) : "");
    i = j + 1;
  }
  return text;
}

std::string vehicle_file(const std::string& vehicle_dir, std::uint32_t vehicle_id) {
  return vehicle_dir + "/vehicle-" + std::to_string(vehicle_id) + ".yaml";
}

void write_vehicle_files(const PlantGroup& group, const std::string& vehicle_dir) {
  for (const auto& f : group.flights) {
    if (!f.vehicle) continue;
    const std::string path = vehicle_file(vehicle_dir, f.vehicle_id);
    std::ofstream out(path);
    out << dynamics::vehicle_yaml(f.vehicle->params, f.vehicle->pipeline_path,
                                  "rotorguard-campaign: vehicle " + std::to_string(f.vehicle_id) + ", drawn (generated)");
    if (!out) throw std::runtime_error(path + ": cannot write");
  }
}

std::string plant_yaml(const scenario::CampaignSpec& spec, const PlantGroup& group, std::uint64_t seed,
                       const std::string& vehicle_dir) {
  YAML::Node root;
  root["clock"] = "lockstep";
  root["duration"] = spec.duration_s;
  root["seed"] = seed & ((1ull << 53) - 1);  // unused: every vehicle has its own
  root["control_rate"] = spec.control_rate_hz;
  root["imu_rate"] = spec.imu_rate_hz;
  if (!spec.imu_pipeline_path.empty()) root["imu_pipeline"] = spec.imu_pipeline_path;
  root["peer_timeout"] = 120.0;
  // One grid for the whole campaign, so that a flight starts at the same place
  // whichever plant flies it.
  const auto side = static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(spec.total_flights()))));
  for (const auto& f : group.flights) {
    const std::size_t i = f.vehicle_id - spec.first_vehicle_id;
    YAML::Node v;
    v["model"] = f.vehicle ? vehicle_file(vehicle_dir, f.vehicle_id) : spec.vehicle_path;
    v["id"] = f.vehicle_id;
    const Eigen::Vector3d grid(static_cast<double>(i / side) * spec.spacing,
                               static_cast<double>(i % side) * spec.spacing, 0.0);
    v["position"] = vec3(f.start + grid);
    v["payload"] = f.payload_kg;
    v["seed"] = f.seed;
    v["tag"] = "mission=" + f.mission_kind + "; label=" + f.label() +
               (spec.fault_reaction == scenario::CampaignSpec::Reaction::kOff
                    ? std::string()
                    : std::string("; reaction=") + (f.reacts ? "on" : "off") +
                          (f.twin_of ? "; twin_of=" + std::to_string(f.twin_of) : std::string()));
    YAML::Node w;
    w["speed"] = f.wind.speed;
    w["direction"] = f.wind.direction;
    w["turbulence_w20"] = f.wind.turbulence_w20;
    for (const auto& g : f.wind.gusts) {
      YAML::Node n;
      n["onset"] = g.onset;
      n["duration"] = g.duration;
      n["amplitude"] = g.amplitude;
      n["direction"] = g.direction;
      n["down"] = g.down;
      n.SetStyle(YAML::EmitterStyle::Flow);
      w["gusts"].push_back(n);
    }
    v["wind"] = w;
    root["vehicles"].push_back(v);
  }
  return emit(root, "rotorguard-campaign '" + spec.name + "', plant " + std::to_string(group.plant_id) +
                        " (generated; faults come from the fault injector)");
}

std::string controller_yaml(const scenario::CampaignSpec& spec, const PlantGroup& group,
                            const std::string& vehicle_dir) {
  YAML::Node root;
  root["vehicle"] = spec.vehicle_path;
  root["gains"] = spec.gains_path;
  root["control_rate"] = spec.control_rate_hz;
  root["peer_timeout"] = 120.0;
  root["missions"]["waypoints_relative_to_start"] = true;
  for (const auto& f : group.flights) {
    const control::MissionConfig& m = f.mission;
    YAML::Node mission;
    mission["type"] = m.type == control::MissionType::kHover ? "hover" : "random";
    mission["altitude_m"] = m.altitude_m;
    if (m.type == control::MissionType::kRandom) {
      YAML::Node r;
      r["seed"] = m.random.seed;
      r["count"] = m.random.count;
      r["box_m"] = m.random.box_m;
      r["min_alt"] = m.random.min_alt;
      r["max_alt"] = m.random.max_alt;
      r["min_speed"] = m.random.min_speed;
      r["max_speed"] = m.random.max_speed;
      mission["random"] = r;
    }
    YAML::Node v;
    v["id"] = f.vehicle_id;
    v["mission"] = mission;
    if (f.vehicle) v["vehicle"] = vehicle_file(vehicle_dir, f.vehicle_id);
    root["missions"]["vehicles"].push_back(v);
  }
  // The reacting flights act on the campaign's detector, each step on its
  // detection one control period back (lockstep: the same run on any machine).
  if (const std::string reacting = reacting_vehicles(group.flights); !reacting.empty()) {
    root["fault_reaction"]["enabled"] = true;
    root["fault_reaction"]["vehicles"] = reacting;
    root["fault_reaction"]["wait_for_detection"] = true;
    root["fault_reaction"]["lag"] = 1.0 / spec.control_rate_hz;
  }
  return emit(root, "rotorguard-campaign '" + spec.name + "', controller of plant " + std::to_string(group.plant_id) +
                        " (generated)");
}

}  // namespace rotorguard::campaign
