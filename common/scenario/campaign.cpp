#include "scenario/campaign.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <numeric>
#include <random>
#include <stdexcept>

#include "config/fields.hpp"
#include "dynamics/imu_pipeline_params.hpp"
#include "util/app.hpp"
#include "util/draw.hpp"

namespace rotorguard::scenario {

using config::Schema;
using dynamics::FaultCondition;

namespace {

constexpr double kTwoPi = 6.283185307179586;
const char* const kConditionKeys[6] = {"hover", "stabilize", "abrupt", "destabilize", "loss_signal", "failure"};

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

}  // namespace rotorguard::scenario

namespace rotorguard::config {
// A range in a campaign spec: [lo, hi].
template <>
struct Codec<scenario::Range> : LoHiCodec<scenario::Range> {};
}  // namespace rotorguard::config

namespace rotorguard::scenario {
namespace {

using S = CampaignSpec;

// The spec's keys, bound to CampaignSpec's fields (their defaults: its
// initialisers), each range checked; the vehicle, family, pipeline and gains
// files, the rotors and the gain switch's own keys are read by the loader.
const config::Fields<S>& campaign_fields() {
  static const config::Fields<S> fields = [] {
    config::Fields<S> f("campaign spec");
    const std::function<std::string(const Range&)> ordered = config::ordered_range<Range>;
    const auto range_at = [&](const std::string& key, const std::string& unit, double min, double max,
                              const std::string& doc, auto ref) {
      f.bind<Range>(key, Schema::Range(unit, min, max, doc), ref, ordered);
    };
    const auto range_of = [&](const std::string& key, const std::string& unit, double min, double max,
                              const std::string& doc, Range S::*member) {
      range_at(key, unit, min, max, doc, [member](S& s) -> Range& { return s.*member; });
    };
    f.bind("name", Schema::String("campaign name"), &S::name);
    f.bind("description", Schema::String("free text"), &S::description);
    f.bind_required("flights", Schema::Integer(1, 1000000, "flights to fly"), &S::flights);
    f.bind("duration", Schema::Number("s", 1, 1e5, "simulated time per flight"), &S::duration_s);
    f.bind("control_rate", Schema::Number("Hz", 10, 10000, "controller rate"), &S::control_rate_hz);
    f.bind("imu_rate", Schema::Number("Hz", 10, 10000, "IMU rate (with an IMU pipeline: its output_rate)"),
           &S::imu_rate_hz);
    f.declare("vehicle", Schema::Path(true, "vehicle YAML"));
    f.declare("vehicle_family", Schema::Path(true, "draw each flight's vehicle from this family YAML "
                                                   "(config/vehicles/*-family.yaml) instead of `vehicle`"));
    f.declare("imu_pipeline", Schema::Path(true, "every flight's autopilot IMU pipeline (config/imu/*.yaml), "
                                                 "instead of the vehicle file's"));
    f.declare("gains", Schema::Path(true, "gain set before any switch"));
    f.bind("vehicles_per_plant", Schema::Integer(0, 4096, "0: flights spread over `jobs` plants"),
           &S::vehicles_per_plant);
    f.bind("jobs", Schema::Integer(0, 256, "plant+controller pairs at once; 0: one per core"), &S::jobs);
    f.bind("start_altitude", Schema::Number("m", 0, 1e4, "> 0: spawn airborne this high"), &S::start_altitude);
    f.bind("spacing", Schema::Number("m", 0.5, 1e4, "grid spacing of a plant's vehicles"), &S::spacing);
    f.bind("first_vehicle_id", Schema::Integer(1, 4000000000LL, "id of the first flight"), &S::first_vehicle_id);
    f.section("labels", "weights of the conditions; a fault condition's weight is spread over `rotors`");
    for (std::size_t c = 0; c < 6; ++c) {
      f.bind<double>(std::string("labels.") + kConditionKeys[c], Schema::Number("", 0, 1e6, "weight"),
                     [c](S& s) -> double& { return s.weights[c]; });
    }
    f.bind("rotors", Schema::List(Schema::Integer(1, 4, "rotor 1-4"), 1, 4, "rotors faults may hit"), &S::rotors);
    f.section("fault", "how faults are drawn");
    range_of("fault.onset", "s", 0, 1e6, "onset", &S::onset);
    range_of("fault.duration", "s", 0, 1e6, "duration, 0 = to the end", &S::fault_duration);
    f.section("fault.severity", "severity range per condition (rotor_fault.hpp)");
    for (std::size_t c = 1; c < 6; ++c) {
      range_at(std::string("fault.severity.") + kConditionKeys[c], "", 0, 1, "severity",
               [c](S& s) -> Range& { return s.severity[c]; });
    }
    range_of("fault.ramp", "s", 0.01, 1e4, "stabilize ramp time", &S::ramp);
    range_of("fault.vibration_force", "N", 0, 100, "destabilize imbalance force per unit severity", &S::vibration_force);
    range_of("fault.blade_imbalance", "N", 0, 1000, "abrupt: the struck blade's imbalance force per unit severity",
             &S::blade_imbalance);
    range_of("fault.dropout_mean", "s", 0.001, 10, "loss_signal mean drop-out", &S::dropout_mean);
    f.section("fault.second", "two faults in one flight: a second fault on another rotor");
    f.bind("fault.second.probability", Schema::Number("", 0, 1, "share of the fault flights with a second fault"),
           &S::second_probability);
    f.bind("fault.second.together", Schema::Number("", 0, 1, "share of those whose second fault starts with the first"),
           &S::second_together);
    range_of("fault.second.gap", "s", 0, 1e6, "the others: the second's onset after the first's", &S::second_gap);
    f.section("fault.second.conditions", "weights of the second fault's conditions (default: 1 each)");
    for (std::size_t c = 1; c < 6; ++c) {
      f.bind<double>(std::string("fault.second.conditions.") + kConditionKeys[c], Schema::Number("", 0, 1e6, "weight"),
                     [c](S& s) -> double& { return s.second_weights[c]; });
    }
    f.section("gain_switch", "the paper's controller fault: switch to another gain set");
    f.bind("gain_switch.probability", Schema::Number("", 0, 1, "share of the flights"), &S::gain_switch_probability);
    f.declare("gain_switch.share_of_hover", Schema::Number("", 0, 1, "share of the hover flights (default: probability)"));
    f.declare("gain_switch.file", Schema::Path(true, "gains YAML switched to"));
    f.declare("gain_switch.at", Schema::Range("s", 0, 1e6, "switch time; absent: at the fault's onset"));
    f.section("wind", "steady wind, Dryden turbulence and gusts");
    range_of("wind.speed", "m/s", 0, 40, "mean wind", &S::wind_speed);
    range_of("wind.direction", "rad", -7, 7, "blowing from", &S::wind_direction);
    range_of("wind.turbulence_w20", "m/s", 0, 40, "wind at 20 ft", &S::turbulence_w20);
    f.section("wind.strong_turbulence", "nominal flights in strong turbulence");
    f.bind("wind.strong_turbulence.share_of_hover", Schema::Number("", 0, 1, "share of the hover flights"),
           &S::strong_turbulence_share);
    range_of("wind.strong_turbulence.turbulence_w20", "m/s", 0, 40, "W20", &S::strong_turbulence_w20);
    f.section("wind.gusts", "1-cosine gusts");
    f.bind("wind.gusts.probability", Schema::Number("", 0, 1, "share of the flights with one gust"), &S::gust_probability);
    range_of("wind.gusts.at", "s", 0, 1e6, "onset", &S::gust_at);
    range_of("wind.gusts.amplitude", "m/s", 0, 40, "peak", &S::gust_amplitude);
    range_of("wind.gusts.duration", "s", 0.05, 600, "length", &S::gust_duration);
    f.section("wind.change", "a mid-flight wind change, redrawn from the same ranges");
    f.bind("wind.change.probability", Schema::Number("", 0, 1, "share of the flights"), &S::wind_change_probability);
    range_of("wind.change.at", "s", 0, 1e6, "time of the change", &S::wind_change_at);
    range_of("payload", "kg", 0, 100, "payload at the centre of gravity", &S::payload);
    f.section("mission", "how missions are drawn");
    f.section("mission.kinds", "weights of the mission kinds");
    f.bind("mission.kinds.hover", Schema::Number("", 0, 1e6, "hold the take-off point"), &S::mission_hover_weight);
    f.bind("mission.kinds.random", Schema::Number("", 0, 1e6, "random waypoints"), &S::mission_random_weight);
    range_of("mission.altitude", "m", 0, 1e4, "take-off altitude above the start", &S::altitude);
    f.bind("mission.box", Schema::Number("m", 0, 1e4, "random missions: half-width around the start"), &S::mission_box);
    range_of("mission.speed", "m/s", 0.05, 30, "segment speed", &S::mission_speed);
    f.bind("mission.waypoints", Schema::Integer(1, 1000, "random missions: waypoints"), &S::mission_waypoints);
    f.section("fault_reaction", "the controller's fault reaction, switched by a live detector in the campaign");
    f.choice<S::Reaction>("fault_reaction.flights",
                          {{"off", S::Reaction::kOff}, {"on", S::Reaction::kOn}, {"paired", S::Reaction::kPaired}},
                          "off: no detector flies; on: every flight's controller reacts to the detector's alarms; "
                          "paired: every flight twice, with the reaction and (vehicle id + flights) without",
                          &S::fault_reaction);
    f.declare("fault_reaction.model", Schema::Path(true, "the detector's model (default: config/models/default.rgm), trained at the campaign's imu_rate"));
    return f;
  }();
  return fields;
}

}  // namespace

Schema campaign_schema() { return campaign_fields().schema(); }

CampaignSpec load_campaign(const std::string& path) {
  const config::Document doc = config::load(path, campaign_schema());
  const YAML::Node& r = doc.root;
  CampaignSpec s = campaign_fields().load(doc);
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
  if (r["fault_reaction"]["model"]) s.detector_model_path = r["fault_reaction"]["model"].as<std::string>();
  if (std::accumulate(s.weights.begin(), s.weights.end(), 0.0) <= 0) {
    throw doc.error_at(r["labels"], "labels", "every weight is 0: no flight to draw");
  }
  const YAML::Node rotors = r["rotors"];
  for (std::size_t i = 0; i < s.rotors.size(); ++i) {
    if (std::find(s.rotors.begin(), s.rotors.begin() + static_cast<std::ptrdiff_t>(i), s.rotors[i]) !=
        s.rotors.begin() + static_cast<std::ptrdiff_t>(i)) {
      throw doc.error_at(rotors[i], "rotors", "rotor " + std::to_string(s.rotors[i]) + " listed twice");
    }
  }
  const YAML::Node second = r["fault"]["second"];
  double second_total = 0;
  for (int c = 1; c < 6; ++c) second_total += s.second_weights[std::size_t(c)];
  if (s.second_probability > 0 && second_total <= 0) {
    throw doc.error_at(second["conditions"], "fault.second.conditions", "every weight is 0: no second fault to draw");
  }
  if (s.second_probability > 0 && s.rotors.size() < 2) {
    throw doc.error_at(second, "fault.second.probability", "a second fault needs another rotor: `rotors` lists one");
  }
  const YAML::Node g = r["gain_switch"];
  s.gain_switch_hover_probability = g["share_of_hover"] ? g["share_of_hover"].as<double>() : s.gain_switch_probability;
  if (g["file"]) s.gain_switch_path = g["file"].as<std::string>();
  if ((s.gain_switch_probability > 0 || s.gain_switch_hover_probability > 0) && s.gain_switch_path.empty()) {
    throw doc.error_at(g, "gain_switch.file", "a gain switch probability > 0 needs a gains file");
  }
  if (const YAML::Node at = g["at"]) {
    s.gain_switch_at = Range{at[0].as<double>(), at[1].as<double>()};
    if (const std::string what = config::ordered_range(*s.gain_switch_at); !what.empty()) {
      throw doc.error_at(at, "gain_switch.at", what);
    }
  }
  if (s.mission_hover_weight + s.mission_random_weight <= 0) {
    throw doc.error_at(r["mission"]["kinds"], "mission.kinds", "every mission weight is 0");
  }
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
    p.reacts = spec.fault_reaction != CampaignSpec::Reaction::kOff;
    flights.push_back(std::move(p));
  }
  if (spec.fault_reaction == CampaignSpec::Reaction::kPaired) {
    // The twins after every drawn flight: their draws are the drawn ones'.
    const std::size_t n = flights.size();
    for (std::size_t i = 0; i < n; ++i) {
      FlightPlan t = flights[i];
      t.vehicle_id = flights[i].vehicle_id + static_cast<std::uint32_t>(n);
      t.reacts = false;
      t.twin_of = flights[i].vehicle_id;
      if (t.gains) t.gains->vehicle_id = t.vehicle_id;
      if (t.wind_change) t.wind_change->vehicle_id = t.vehicle_id;
      flights.push_back(std::move(t));
    }
  }
  return flights;
}

const char* reaction_name(CampaignSpec::Reaction r) noexcept {
  switch (r) {
    case CampaignSpec::Reaction::kOn: return "on";
    case CampaignSpec::Reaction::kPaired: return "paired";
    default: return "off";
  }
}

CampaignSpec::Reaction parse_reaction(const std::string& text, const std::string& origin) {
  for (auto r : {CampaignSpec::Reaction::kOff, CampaignSpec::Reaction::kOn, CampaignSpec::Reaction::kPaired}) {
    if (text == reaction_name(r)) return r;
  }
  throw std::invalid_argument(origin + " '" + text + "': expected off, on or paired");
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
  if (!source.fault_reaction.empty()) spec.fault_reaction = parse_reaction(source.fault_reaction, "--fault-reaction");
  return scenario_of(shard_of(draw_campaign(spec, source.seed), parse_shard(source.shard)), spec.name, source.seed);
}

config::FileSchema campaign_file_schema() { return {"campaign spec", "config/campaigns/*.yaml", campaign_schema}; }

}  // namespace rotorguard::scenario
