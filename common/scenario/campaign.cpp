#include "scenario/campaign.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>

#include "dynamics/imu_pipeline_params.hpp"
#include "util/app.hpp"
#include "util/draw.hpp"

namespace rotorguard::scenario {

using config::Schema;
using dynamics::FaultCondition;

namespace {

constexpr double kTwoPi = 6.283185307179586;
const char* const kConditionKeys[6] = {"hover", "stabilize", "abrupt", "destabilize", "loss_signal", "failure"};

YAML::Node pair(double lo, double hi) { return Schema::range_default(lo, hi); }
Schema range(const std::string& unit, double min, double max, const std::string& doc) {
  return Schema::Range(unit, min, max, doc);
}
double unit(std::mt19937_64& rng) { return util::uniform01(rng); }
double draw(std::mt19937_64& rng, const Range& r) { return util::uniform(rng, r.lo, r.hi); }
bool chance(std::mt19937_64& rng, double p) { return p > 0 && unit(rng) < p; }

// A fault's values after its severity and onset, from g in this order (the
// order every campaign's draws depend on): duration, ramp, vibration force,
// drop-out mean, drop-out seed, then a struck blade's imbalance (an abrupt
// fault's vibration force: where and how much of it broke off, not only how
// much thrust it lost).
void draw_fault_values(std::mt19937_64& g, const CampaignSpec& spec, dynamics::RotorFault& f) {
  f.duration_s = draw(g, spec.fault_duration);
  f.ramp_s = draw(g, spec.ramp);
  f.vibration_force = draw(g, spec.vibration_force);
  f.dropout_mean_s = draw(g, spec.dropout_mean);
  f.seed = (g() >> 11) | 1;
  const double blade = draw(g, spec.blade_imbalance);
  if (f.condition == FaultCondition::kAbrupt) f.vibration_force = blade;
}

// The second fault of a flight whose first is `first`, or none: from its own
// stream (the flight's seed, mixed), so the first stream's draws stay as they were.
std::optional<dynamics::RotorFault> draw_second_fault(const CampaignSpec& spec, std::uint64_t flight_seed,
                                                      const dynamics::RotorFault& first) {
  std::mt19937_64 g(flight_seed ^ 0xD1B54A32D192ED03ull);
  if (!chance(g, spec.second_probability)) return std::nullopt;
  double total = 0;
  for (int c = 1; c < 6; ++c) total += spec.second_weights[c];
  double pick = unit(g) * total;
  int condition = 5;
  for (int c = 1; c < 6; ++c) {
    if (spec.second_weights[c] <= 0) continue;
    condition = c;
    if ((pick -= spec.second_weights[c]) < 0) break;
  }
  std::vector<int> others;
  for (int r : spec.rotors)
    if (r != first.rotor) others.push_back(r);
  dynamics::RotorFault f;
  f.condition = static_cast<FaultCondition>(condition);
  f.rotor = others[g() % others.size()];
  f.severity = draw(g, spec.severity[condition]);
  f.onset_s = first.onset_s + (chance(g, spec.second_together) ? 0.0 : draw(g, spec.second_gap));
  draw_fault_values(g, spec, f);
  return f;
}

}  // namespace

Schema campaign_schema() {
  Schema labels = Schema::Map("weights of the conditions; a fault condition's weight is spread over `rotors`");
  for (const char* k : kConditionKeys) labels.optional(k, Schema::Number("", 0, 1e6, "weight"), YAML::Node(1.0));
  Schema severity = Schema::Map("severity range per condition (rotor_fault.hpp)");
  const double sev[6][2] = {{0, 0}, {0.1, 0.4}, {0.15, 0.6}, {0.3, 1.0}, {0.1, 0.4}, {1, 1}};
  for (int c = 1; c < 6; ++c) {
    severity.optional(kConditionKeys[c], range("", 0, 1, "severity"), pair(sev[c][0], sev[c][1]));
  }
  Schema second_conditions = Schema::Map("weights of the second fault's conditions (default: 1 each)");
  for (int c = 1; c < 6; ++c) second_conditions.optional(kConditionKeys[c], Schema::Number("", 0, 1e6, "weight"), YAML::Node(1.0));
  Schema second = Schema::Map("two faults in one flight: a second fault on another rotor")
                      .optional("probability", Schema::Number("", 0, 1, "share of the fault flights with a second fault"),
                                YAML::Node(0.0))
                      .optional("together", Schema::Number("", 0, 1, "share of those whose second fault starts with the first"),
                                YAML::Node(0.5))
                      .optional("gap", range("s", 0, 1e6, "the others: the second's onset after the first's"), pair(2, 10))
                      .optional("conditions", second_conditions, YAML::Node(YAML::NodeType::Map));
  Schema fault = Schema::Map("how faults are drawn")
                     .optional("onset", range("s", 0, 1e6, "onset"), pair(10, 40))
                     .optional("duration", range("s", 0, 1e6, "duration, 0 = to the end"), pair(0, 0))
                     .optional("severity", severity, YAML::Node(YAML::NodeType::Map))
                     .optional("ramp", range("s", 0.01, 1e4, "stabilize ramp time"), pair(3, 10))
                     .optional("vibration_force", range("N", 0, 100, "destabilize imbalance force per unit severity"), pair(1, 3))
                     .optional("blade_imbalance", range("N", 0, 1000, "abrupt: the struck blade's imbalance force per unit severity"),
                               pair(5, 20))
                     .optional("dropout_mean", range("s", 0.001, 10, "loss_signal mean drop-out"), pair(0.02, 0.1))
                     .optional("second", second, YAML::Node(YAML::NodeType::Map));
  Schema gain_switch = Schema::Map("the paper's controller fault: switch to another gain set")
                           .optional("probability", Schema::Number("", 0, 1, "share of the flights"), YAML::Node(0.0))
                           .optional("share_of_hover", Schema::Number("", 0, 1, "share of the hover flights (default: probability)"))
                           .optional("file", Schema::Path(true, "gains YAML switched to"))
                           .optional("at", range("s", 0, 1e6, "switch time; absent: at the fault's onset"));
  Schema gusts = Schema::Map("1-cosine gusts")
                     .optional("probability", Schema::Number("", 0, 1, "share of the flights with one gust"), YAML::Node(0.0))
                     .optional("at", range("s", 0, 1e6, "onset"), pair(5, 50))
                     .optional("amplitude", range("m/s", 0, 40, "peak"), pair(1, 5))
                     .optional("duration", range("s", 0.05, 600, "length"), pair(0.5, 3));
  Schema change = Schema::Map("a mid-flight wind change, redrawn from the same ranges")
                      .optional("probability", Schema::Number("", 0, 1, "share of the flights"), YAML::Node(0.0))
                      .optional("at", range("s", 0, 1e6, "time of the change"), pair(10, 50));
  Schema strong = Schema::Map("nominal flights in strong turbulence")
                      .optional("share_of_hover", Schema::Number("", 0, 1, "share of the hover flights"), YAML::Node(0.0))
                      .optional("turbulence_w20", range("m/s", 0, 40, "W20"), pair(10, 15));
  Schema wind = Schema::Map("steady wind, Dryden turbulence and gusts")
                    .optional("speed", range("m/s", 0, 40, "mean wind"), pair(0, 0))
                    .optional("direction", range("rad", -7, 7, "blowing from"), pair(0, kTwoPi))
                    .optional("turbulence_w20", range("m/s", 0, 40, "wind at 20 ft"), pair(0, 0))
                    .optional("strong_turbulence", strong, YAML::Node(YAML::NodeType::Map))
                    .optional("gusts", gusts, YAML::Node(YAML::NodeType::Map))
                    .optional("change", change, YAML::Node(YAML::NodeType::Map));
  Schema kinds = Schema::Map("weights of the mission kinds")
                     .optional("hover", Schema::Number("", 0, 1e6, "hold the take-off point"), YAML::Node(1.0))
                     .optional("random", Schema::Number("", 0, 1e6, "random waypoints"), YAML::Node(1.0));
  Schema mission = Schema::Map("how missions are drawn")
                       .optional("kinds", kinds, YAML::Node(YAML::NodeType::Map))
                       .optional("altitude", range("m", 0, 1e4, "take-off altitude above the start"), pair(5, 10))
                       .optional("box", Schema::Number("m", 0, 1e4, "random missions: half-width around the start"), YAML::Node(10.0))
                       .optional("speed", range("m/s", 0.05, 30, "segment speed"), pair(0.5, 3))
                       .optional("waypoints", Schema::Integer(1, 1000, "random missions: waypoints"), YAML::Node(5));
  YAML::Node rotors(YAML::NodeType::Sequence);
  for (int r = 1; r <= 4; ++r) rotors.push_back(r);
  return Schema::Map("campaign spec")
      .optional("name", Schema::String("campaign name"), YAML::Node("campaign"))
      .optional("description", Schema::String("free text"), YAML::Node(""))
      .required("flights", Schema::Integer(1, 1000000, "flights to fly"))
      .optional("duration", Schema::Number("s", 1, 1e5, "simulated time per flight"), YAML::Node(60.0))
      .optional("control_rate", Schema::Number("Hz", 10, 10000, "controller rate"), YAML::Node(250.0))
      .optional("imu_rate", Schema::Number("Hz", 10, 10000, "IMU rate (with an IMU pipeline: its output_rate)"),
                YAML::Node(500.0))
      .optional("vehicle", Schema::Path(true, "vehicle YAML"))
      .optional("vehicle_family", Schema::Path(true, "draw each flight's vehicle from this family YAML "
                                                     "(config/vehicles/*-family.yaml) instead of `vehicle`"))
      .optional("imu_pipeline", Schema::Path(true, "every flight's autopilot IMU pipeline (config/imu/*.yaml), "
                                                   "instead of the vehicle file's"))
      .optional("gains", Schema::Path(true, "gain set before any switch"))
      .optional("vehicles_per_plant", Schema::Integer(0, 4096, "0: flights spread over `jobs` plants"), YAML::Node(0))
      .optional("jobs", Schema::Integer(0, 256, "plant+controller pairs at once; 0: one per core"), YAML::Node(0))
      .optional("start_altitude", Schema::Number("m", 0, 1e4, "> 0: spawn airborne this high"), YAML::Node(0.0))
      .optional("spacing", Schema::Number("m", 0.5, 1e4, "grid spacing of a plant's vehicles"), YAML::Node(20.0))
      .optional("first_vehicle_id", Schema::Integer(1, 4000000000LL, "id of the first flight"), YAML::Node(1))
      .optional("labels", labels, YAML::Node(YAML::NodeType::Map))
      .optional("rotors", Schema::List(Schema::Integer(1, 4, "rotor 1-4"), 1, 4, "rotors faults may hit"), rotors)
      .optional("fault", fault, YAML::Node(YAML::NodeType::Map))
      .optional("gain_switch", gain_switch, YAML::Node(YAML::NodeType::Map))
      .optional("wind", wind, YAML::Node(YAML::NodeType::Map))
      .optional("payload", range("kg", 0, 100, "payload at the centre of gravity"), pair(0, 0))
      .optional("mission", mission, YAML::Node(YAML::NodeType::Map));
}

CampaignSpec load_campaign(const std::string& path) {
  const config::Document doc = config::load(path, campaign_schema());
  const YAML::Node& r = doc.root;
  auto rng_of = [&](const YAML::Node& n, const std::string& key) {
    Range x{n[0].as<double>(), n[1].as<double>()};
    if (x.lo > x.hi) throw doc.error_at(n, key, "range [lo, hi] has lo > hi");
    return x;
  };
  CampaignSpec s;
  s.name = r["name"].as<std::string>();
  s.description = r["description"].as<std::string>();
  s.flights = r["flights"].as<int>();
  s.duration_s = r["duration"].as<double>();
  s.control_rate_hz = r["control_rate"].as<double>();
  s.imu_rate_hz = r["imu_rate"].as<double>();
  s.vehicle_path = r["vehicle"] ? r["vehicle"].as<std::string>() : util::resolve_shipped("config/vehicles/iris.yaml");
  if (r["vehicle_family"]) {
    s.vehicle_family_path = r["vehicle_family"].as<std::string>();
    s.family = dynamics::load_vehicle_family(s.vehicle_family_path);
  }
  if (r["imu_pipeline"]) {
    s.imu_pipeline_path = r["imu_pipeline"].as<std::string>();
    const dynamics::ImuPipelineParams pipe = dynamics::load_imu_pipeline(s.imu_pipeline_path);
    if (std::abs(pipe.output_rate_hz - s.imu_rate_hz) > 1e-9 * s.imu_rate_hz) {
      throw doc.error_at(r["imu_rate"], "imu_rate",
                         std::to_string(s.imu_rate_hz) + " Hz, but the IMU pipeline '" + pipe.name + "' outputs " +
                             std::to_string(pipe.output_rate_hz) + " Hz: set imu_rate to that");
    }
  }
  s.gains_path = r["gains"] ? r["gains"].as<std::string>() : util::resolve_shipped("config/gains/paper_table1.yaml");
  s.vehicles_per_plant = r["vehicles_per_plant"].as<int>();
  s.jobs = r["jobs"].as<int>();
  s.start_altitude = r["start_altitude"].as<double>();
  s.spacing = r["spacing"].as<double>();
  s.first_vehicle_id = r["first_vehicle_id"].as<std::uint32_t>();
  double total = 0;
  for (int c = 0; c < 6; ++c) total += s.weights[c] = r["labels"][kConditionKeys[c]].as<double>();
  if (total <= 0) throw doc.error_at(r["labels"], "labels", "every weight is 0: no flight to draw");
  s.rotors.clear();
  for (const YAML::Node& n : r["rotors"]) {
    const int k = n.as<int>();
    if (std::find(s.rotors.begin(), s.rotors.end(), k) != s.rotors.end()) {
      throw doc.error_at(n, "rotors", "rotor " + std::to_string(k) + " listed twice");
    }
    s.rotors.push_back(k);
  }
  const YAML::Node f = r["fault"];
  s.onset = rng_of(f["onset"], "fault.onset");
  s.fault_duration = rng_of(f["duration"], "fault.duration");
  for (int c = 1; c < 6; ++c) {
    s.severity[c] = rng_of(f["severity"][kConditionKeys[c]], std::string("fault.severity.") + kConditionKeys[c]);
  }
  s.ramp = rng_of(f["ramp"], "fault.ramp");
  s.vibration_force = rng_of(f["vibration_force"], "fault.vibration_force");
  s.blade_imbalance = rng_of(f["blade_imbalance"], "fault.blade_imbalance");
  s.dropout_mean = rng_of(f["dropout_mean"], "fault.dropout_mean");
  const YAML::Node second = f["second"];
  s.second_probability = second["probability"].as<double>();
  s.second_together = second["together"].as<double>();
  s.second_gap = rng_of(second["gap"], "fault.second.gap");
  double second_total = 0;
  for (int c = 1; c < 6; ++c) second_total += s.second_weights[c] = second["conditions"][kConditionKeys[c]].as<double>();
  if (s.second_probability > 0 && second_total <= 0) {
    throw doc.error_at(second["conditions"], "fault.second.conditions", "every weight is 0: no second fault to draw");
  }
  if (s.second_probability > 0 && s.rotors.size() < 2) {
    throw doc.error_at(second, "fault.second.probability", "a second fault needs another rotor: `rotors` lists one");
  }
  const YAML::Node g = r["gain_switch"];
  s.gain_switch_probability = g["probability"].as<double>();
  s.gain_switch_hover_probability = g["share_of_hover"] ? g["share_of_hover"].as<double>() : s.gain_switch_probability;
  if (g["file"]) s.gain_switch_path = g["file"].as<std::string>();
  if ((s.gain_switch_probability > 0 || s.gain_switch_hover_probability > 0) && s.gain_switch_path.empty()) {
    throw doc.error_at(g, "gain_switch.file", "a gain switch probability > 0 needs a gains file");
  }
  if (g["at"]) s.gain_switch_at = rng_of(g["at"], "gain_switch.at");
  const YAML::Node w = r["wind"];
  s.wind_speed = rng_of(w["speed"], "wind.speed");
  s.wind_direction = rng_of(w["direction"], "wind.direction");
  s.turbulence_w20 = rng_of(w["turbulence_w20"], "wind.turbulence_w20");
  s.strong_turbulence_share = w["strong_turbulence"]["share_of_hover"].as<double>();
  s.strong_turbulence_w20 = rng_of(w["strong_turbulence"]["turbulence_w20"], "wind.strong_turbulence.turbulence_w20");
  s.gust_probability = w["gusts"]["probability"].as<double>();
  s.gust_at = rng_of(w["gusts"]["at"], "wind.gusts.at");
  s.gust_amplitude = rng_of(w["gusts"]["amplitude"], "wind.gusts.amplitude");
  s.gust_duration = rng_of(w["gusts"]["duration"], "wind.gusts.duration");
  s.wind_change_probability = w["change"]["probability"].as<double>();
  s.wind_change_at = rng_of(w["change"]["at"], "wind.change.at");
  s.payload = rng_of(r["payload"], "payload");
  const YAML::Node m = r["mission"];
  s.mission_hover_weight = m["kinds"]["hover"].as<double>();
  s.mission_random_weight = m["kinds"]["random"].as<double>();
  if (s.mission_hover_weight + s.mission_random_weight <= 0) {
    throw doc.error_at(m["kinds"], "mission.kinds", "every mission weight is 0");
  }
  s.altitude = rng_of(m["altitude"], "mission.altitude");
  s.mission_box = m["box"].as<double>();
  s.mission_speed = rng_of(m["speed"], "mission.speed");
  s.mission_waypoints = m["waypoints"].as<int>();
  return s;
}

std::string FlightPlan::label() const { return dynamics::label_name(condition, rotor); }

std::vector<FlightPlan> draw_campaign(const CampaignSpec& spec, std::uint64_t seed) {
  // The labels, in balance: first the conditions by their weights (largest
  // remainder: floor shares, then the biggest fractions get one more), then each
  // condition's flights evenly over the rotors, the odd ones going to rotors
  // that differ from condition to condition.
  std::vector<std::pair<double, int>> rest;
  std::array<int, 6> per_condition{};
  double total = 0;
  for (double w : spec.weights) total += w;
  int assigned = 0;
  for (int c = 0; c < 6; ++c) {
    const double exact = spec.flights * spec.weights[c] / total;
    per_condition[c] = static_cast<int>(std::floor(exact));
    assigned += per_condition[c];
    if (spec.weights[c] > 0) rest.emplace_back(exact - per_condition[c], c);
  }
  std::stable_sort(rest.begin(), rest.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (std::size_t j = 0; assigned < spec.flights; ++j, ++assigned) ++per_condition[rest[j % rest.size()].second];
  struct Label {
    FaultCondition condition;
    int rotor;
  };
  std::vector<Label> order;
  int odd = 0;  // rotates the odd flights over the rotors
  for (int c = 0; c < 6; ++c) {
    const auto cond = static_cast<FaultCondition>(c);
    if (cond == FaultCondition::kHover) {
      order.insert(order.end(), per_condition[c], Label{cond, 0});
      continue;
    }
    const int n_rotors = static_cast<int>(spec.rotors.size());
    for (int i = 0; i < per_condition[c]; ++i) {
      const int k = i < per_condition[c] / n_rotors * n_rotors ? i % n_rotors : odd++ % n_rotors;
      order.push_back({cond, spec.rotors[static_cast<std::size_t>(k)]});
    }
  }
  std::mt19937_64 rng(seed);
  for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng() % i]);  // Fisher-Yates

  auto draw_wind = [&](std::mt19937_64& g, double w20) {
    dynamics::WindParams w;
    w.speed = draw(g, spec.wind_speed);
    w.direction = draw(g, spec.wind_direction);
    w.turbulence_w20 = w20 >= 0 ? w20 : draw(g, spec.turbulence_w20);
    return w;
  };

  std::vector<FlightPlan> flights;
  flights.reserve(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    const Label& l = order[i];
    FlightPlan p;
    p.vehicle_id = spec.first_vehicle_id + static_cast<std::uint32_t>(i);
    p.seed = rng() >> 11;  // 53 bits: exact in YAML, JSON and SQLite alike
    std::mt19937_64 g(p.seed);  // one stream per flight: its draws do not shift the others'
    p.condition = l.condition;
    p.rotor = l.rotor;
    const double onset = draw(g, spec.onset);
    if (l.condition != FaultCondition::kHover) {
      dynamics::RotorFault f;
      f.condition = l.condition;
      f.rotor = l.rotor;
      f.severity = draw(g, spec.severity[static_cast<int>(l.condition)]);
      f.onset_s = onset;
      draw_fault_values(g, spec, f);
      p.fault = f;
      if (spec.second_probability > 0) p.second_fault = draw_second_fault(spec, p.seed, f);
    }
    if (chance(g, l.condition == FaultCondition::kHover ? spec.gain_switch_hover_probability
                                                        : spec.gain_switch_probability)) {
      const double at = spec.gain_switch_at ? draw(g, *spec.gain_switch_at) : onset;
      p.gains = gain_switch_from_file(p.vehicle_id, at, spec.gain_switch_path);
    }
    const bool strong = l.condition == FaultCondition::kHover && chance(g, spec.strong_turbulence_share);
    p.wind = draw_wind(g, strong ? draw(g, spec.strong_turbulence_w20) : -1.0);
    if (chance(g, spec.gust_probability)) {
      dynamics::WindParams::Gust gust;
      gust.onset = draw(g, spec.gust_at);
      gust.amplitude = draw(g, spec.gust_amplitude);
      gust.duration = draw(g, spec.gust_duration);
      gust.direction = draw(g, spec.wind_direction);
      p.wind.gusts.push_back(gust);
    }
    if (chance(g, spec.wind_change_probability)) {
      WindChange c;
      c.vehicle_id = p.vehicle_id;
      c.at_s = draw(g, spec.wind_change_at);
      c.wind = draw_wind(g, strong ? p.wind.turbulence_w20 : -1.0);
      c.wind.gusts = p.wind.gusts;  // gusts are absolute in time: a change keeps them
      p.wind_change = c;
    }
    p.payload_kg = draw(g, spec.payload);
    const double hover_share = spec.mission_hover_weight / (spec.mission_hover_weight + spec.mission_random_weight);
    const bool hover = unit(g) < hover_share;
    p.mission_kind = hover ? "hover" : "random";
    p.mission.type = hover ? control::MissionType::kHover : control::MissionType::kRandom;
    p.mission.altitude_m = spec.start_altitude > 0 ? 0.0 : draw(g, spec.altitude);
    p.mission.random.seed = g() >> 11;
    p.mission.random.count = spec.mission_waypoints;
    p.mission.random.box_m = spec.mission_box;
    p.mission.random.min_alt = spec.start_altitude > 0 ? 0.0 : p.mission.altitude_m * 0.5;
    p.mission.random.max_alt = spec.start_altitude > 0 ? 5.0 : p.mission.altitude_m * 1.5;
    p.mission.random.min_speed = spec.mission_speed.lo;
    p.mission.random.max_speed = std::max(spec.mission_speed.hi, spec.mission_speed.lo);
    p.start = Eigen::Vector3d(0, 0, -spec.start_altitude);
    if (spec.flown && spec.scale_from) {
      const double thrust = spec.flown->hover_thrust_per_rotor() / spec.scale_from->hover_thrust_per_rotor();
      p.scale_forces(thrust);
      p.payload_kg *= spec.flown->mass / spec.scale_from->mass;
    } else if (spec.family) {
      // Its own draw (its own stream); forces and payload to its size.
      p.vehicle = dynamics::draw_vehicle(*spec.family, seed, p.vehicle_id);
      const dynamics::VehicleParams& v = p.vehicle->params;
      const double thrust = v.hover_thrust_per_rotor() / spec.family->base.hover_thrust_per_rotor();
      p.scale_forces(thrust);
      p.payload_kg *= v.mass / spec.family->base.mass;
    }
    flights.push_back(std::move(p));
  }
  return flights;
}

void fly_vehicle(CampaignSpec& s, const std::string& vehicle_path) {
  dynamics::VehicleParams flown = dynamics::load_vehicle(vehicle_path);
  s.scale_from = s.family ? s.family->base : dynamics::load_vehicle(s.vehicle_path);
  s.flown = std::move(flown);
  s.vehicle_path = vehicle_path;
  s.family.reset();
  s.vehicle_family_path.clear();
}

ShardSpec parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  ShardSpec s;
  try {
    std::size_t a = 0, b = 0;
    if (slash == std::string::npos) throw std::invalid_argument("no '/'");
    s.index = std::stoi(text.substr(0, slash), &a);
    s.count = std::stoi(text.substr(slash + 1), &b);
    if (a != slash || b != text.size() - slash - 1) throw std::invalid_argument("trailing text");
  } catch (const std::exception&) {
    throw std::invalid_argument("--shard '" + text + "': expected I/N, the I-th of N shards (1 <= I <= N)");
  }
  if (s.count < 1 || s.index < 1 || s.index > s.count) {
    throw std::invalid_argument("--shard '" + text + "': expected I/N with 1 <= I <= N");
  }
  return s;
}

std::vector<FlightPlan> shard_of(const std::vector<FlightPlan>& flights, const ShardSpec& shard) {
  std::vector<FlightPlan> out;
  for (std::size_t i = static_cast<std::size_t>(shard.index - 1); i < flights.size(); i += static_cast<std::size_t>(shard.count))
    out.push_back(flights[i]);
  return out;
}

Scenario scenario_of(const std::vector<FlightPlan>& flights, const std::string& name, std::uint64_t seed) {
  Scenario s;
  s.name = name;
  s.seed = seed;
  for (const FlightPlan& p : flights) {
    if (p.fault) s.events.push_back({p.vehicle_id, *p.fault});
    if (p.second_fault) s.events.push_back({p.vehicle_id, *p.second_fault});
    if (p.gains) s.gains.push_back(*p.gains);
    if (p.wind_change) s.winds.push_back(*p.wind_change);
  }
  return s;
}

Scenario load_or_draw(const ScenarioSource& source) {
  if (source.scenario_path.empty() == source.campaign_path.empty()) {
    throw std::invalid_argument("a scenario comes from a scenario file or a campaign spec, one of the two");
  }
  if (!source.scenario_path.empty()) return load_scenario(util::resolve_shipped(source.scenario_path));
  CampaignSpec spec = load_campaign(util::resolve_shipped(source.campaign_path));
  if (source.flights > 0) spec.flights = source.flights;
  if (!source.vehicle.empty()) fly_vehicle(spec, source.vehicle);
  return scenario_of(shard_of(draw_campaign(spec, source.seed), parse_shard(source.shard)), spec.name, source.seed);
}

config::FileSchema campaign_file_schema() { return {"campaign spec", "config/campaigns/*.yaml", campaign_schema}; }

}  // namespace rotorguard::scenario
