// A campaign spec: how to draw N randomised, labelled flights (mission, wind,
// payload, fault condition, rotor, severity, onset, seed) from one seed. The
// fault injector plays the drawn scenario (rotorguard-fault-injector --campaign),
// and rotorguard-campaign flies it with the real services. Presets live in
// config/campaigns/.
//
// Labels are assigned in balance, not drawn: the flights are split over the
// conditions in proportion to their weights (largest remainder), each
// condition's flights evenly over `rotors`, then shuffled with the seed. With
// hover weighted 1 and each fault condition 4 (config/campaigns/default.yaml),
// the 21 labels of docs/architecture.md come out equal; with all weights 1 the 6 conditions do.
// Every other quantity is drawn uniformly from its [lo, hi] range.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "config/schema.hpp"
#include "control/mission.hpp"
#include "dynamics/rotor_fault.hpp"
#include "dynamics/vehicle_family.hpp"
#include "dynamics/wind.hpp"
#include "scenario/scenario.hpp"
#include "config/print_schema.hpp"

namespace rotorguard::scenario {

struct Range {
  double lo = 0, hi = 0;
};

struct CampaignSpec {
  std::string name = "campaign";
  std::string description;
  int flights = 10;
  double duration_s = 60.0;
  double control_rate_hz = 250.0;
  double imu_rate_hz = 500.0;
  std::string vehicle_path;       // vehicle YAML (resolved)
  // Each flight's vehicle drawn from this family instead (vehicle_family.hpp);
  // its fault forces (vibration_force, blade_imbalance) and payload are then
  // per the Iris-sized base and scale with the drawn vehicle's hover thrust
  // and mass.
  std::string vehicle_family_path;  // resolved; empty: every flight flies vehicle_path
  std::optional<dynamics::VehicleFamily> family;
  // A campaign flown on one vehicle file instead of its own vehicle or family
  // (fly_vehicle, rotorguard-campaign --vehicle): the fault forces and
  // payloads scale from `scale_from` (the spec's vehicle, or its family's base)
  // to `flown` as a family draw's do.
  std::optional<dynamics::VehicleParams> scale_from, flown;
  std::string imu_pipeline_path;  // every flight's IMU pipeline profile (resolved); empty: the vehicle file's
  std::string gains_path;         // the controllers' gain set before any switch (resolved)
  int vehicles_per_plant = 0;     // 0: spread the flights over `jobs` plants
  int jobs = 0;                   // plant+controller pairs flying at once; 0: one per core
  double start_altitude = 0.0;    // > 0: spawn airborne this high, missions start there
  double spacing = 20.0;          // grid spacing of the vehicles of a plant [m]
  std::uint32_t first_vehicle_id = 1;

  std::array<double, 6> weights{1, 1, 1, 1, 1, 1};  // by dynamics::FaultCondition
  std::vector<int> rotors{1, 2, 3, 4};

  Range onset{10, 40};
  Range fault_duration{0, 0};     // 0: to the end of the flight
  // by condition (hover unused): stabilize 0.1-0.4, abrupt 0.15-0.6, destabilize 0.3-1, loss_signal 0.1-0.4, failure 1
  std::array<Range, 6> severity{Range{0, 0}, Range{0.1, 0.4}, Range{0.15, 0.6}, Range{0.3, 1.0}, Range{0.1, 0.4}, Range{1, 1}};
  Range ramp{3, 10};
  Range vibration_force{1, 3};   // destabilize [N per unit severity]
  Range blade_imbalance{5, 20};  // abrupt [N per unit severity]
  Range dropout_mean{0.02, 0.1};
  // Two faults in one flight: this share of the fault flights gets a second
  // fault on another of `rotors`, its condition drawn by the fault conditions'
  // weights (second_weights), its values from the same ranges. `together`:
  // the share of those whose second fault starts with the first; the others
  // start it second_gap after the first's onset (in sequence; both then last
  // as drawn). Drawn from the flight's own second stream, so a spec without
  // it gives the flights it gave before.
  double second_probability = 0.0;
  double second_together = 0.5;
  Range second_gap{2, 10};
  std::array<double, 6> second_weights{0, 1, 1, 1, 1, 1};  // by condition; hover unused

  double gain_switch_probability = 0.0;
  double gain_switch_hover_probability = 0.0;  // the same for hover flights (share_of_hover)
  std::string gain_switch_path;   // resolved
  std::optional<Range> gain_switch_at;  // none: at the fault's onset (hover: a draw from `onset`)

  Range wind_speed{0, 0};
  Range wind_direction{0, 6.283185307179586};
  Range turbulence_w20{0, 0};
  double strong_turbulence_share = 0.0;  // of the hover flights, flown in...
  Range strong_turbulence_w20{10, 15};   // ...this turbulence instead
  double gust_probability = 0.0;
  Range gust_at{5, 50};
  Range gust_amplitude{1, 5};
  Range gust_duration{0.5, 3};
  double wind_change_probability = 0.0;
  Range wind_change_at{10, 50};

  Range payload{0, 0};

  double mission_hover_weight = 1.0;
  double mission_random_weight = 1.0;
  Range altitude{5, 10};          // take-off altitude above the start (ground starts)
  double mission_box = 10.0;      // random missions: half-width around the start [m]
  Range mission_speed{0.5, 3.0};
  int mission_waypoints = 5;

  // The controller's fault reaction, switched by a live detector (an
  // inference service in the campaign, lockstep on its detections): off, on
  // for every flight, or paired — every flight flown twice, the first with
  // the reaction and its twin (vehicle id + flights) without, the same
  // faults, winds and missions, so that survival with and without is
  // compared on equal terms.
  enum class Reaction { kOff, kOn, kPaired };
  Reaction fault_reaction = Reaction::kOff;
  std::string detector_model_path;  // the detector's model (resolved); empty: config/models/default.rgm
  // Flights the campaign flies: `flights`, twice over when paired.
  int total_flights() const noexcept { return fault_reaction == Reaction::kPaired ? 2 * flights : flights; }
};
// "off", "on", "paired"; parse throws std::invalid_argument naming `origin`.
const char* reaction_name(CampaignSpec::Reaction r) noexcept;
CampaignSpec::Reaction parse_reaction(const std::string& text, const std::string& origin);

config::Schema campaign_schema();
config::FileSchema campaign_file_schema();
// Throws config::ConfigError "file:line: key: what".
CampaignSpec load_campaign(const std::string& path);
// Every flight of `s` on the vehicle file at `vehicle_path` (loaded and
// checked here; throws naming it), its family dropped; the flights are drawn
// as before (the same faults, winds, missions for a seed) and their fault
// forces and payloads scaled to the vehicle's hover thrust and mass.
void fly_vehicle(CampaignSpec& s, const std::string& vehicle_path);

struct FlightPlan {
  std::uint32_t vehicle_id = 1;
  std::uint64_t seed = 1;              // the flight's own seed (IMU noise, wind, missions)
  dynamics::FaultCondition condition = dynamics::FaultCondition::kHover;
  int rotor = 0;                       // 0 for hover
  std::optional<dynamics::RotorFault> fault;
  std::optional<dynamics::RotorFault> second_fault;  // on another rotor (CampaignSpec::second_probability)
  std::optional<GainSwitch> gains;     // a switch to gain_switch_path
  dynamics::WindParams wind;
  std::optional<WindChange> wind_change;
  double payload_kg = 0.0;
  control::MissionConfig mission;
  std::string mission_kind;            // "hover" or "random"
  Eigen::Vector3d start{0, 0, 0};      // NED, before the plant's grid offset
  std::optional<dynamics::DrawnVehicle> vehicle;  // the family's draw (CampaignSpec::family); none: the spec's vehicle
  // The controller reacts to the detector's alarms (CampaignSpec::fault_reaction);
  // a paired campaign's twin of a reacting flight has the reacting one's id in twin_of.
  bool reacts = false;
  std::uint32_t twin_of = 0;
  // The label docs/architecture.md writes: "hover", "rotor 2 failure", ...
  std::string label() const;
  // Both faults' vibration forces times `factor` (a vehicle's hover thrust against the spec's).
  void scale_forces(double factor) noexcept {
    for (auto* f : {&fault, &second_fault})
      if (*f) (*f)->vibration_force *= factor;
  }
};

// The flights of spec drawn from seed: the same spec and seed give the same
// flights on every machine.
std::vector<FlightPlan> draw_campaign(const CampaignSpec& spec, std::uint64_t seed);
// Shard `index` (1..count) of a campaign's flights: every count-th flight from
// the index-th, vehicle ids and draws as in the whole campaign, so that the
// shards' recordings merged (recording::merge_recordings) are the whole
// campaign's. "I/N" parses as ShardSpec; throws std::invalid_argument naming
// the text.
struct ShardSpec {
  int index = 1, count = 1;
};
ShardSpec parse_shard(const std::string& text);
std::vector<FlightPlan> shard_of(const std::vector<FlightPlan>& flights, const ShardSpec& shard);

// The injector's part of the flights: faults, gain switches and wind changes.
Scenario scenario_of(const std::vector<FlightPlan>& flights, const std::string& name, std::uint64_t seed);

// Where a fault injector's scenario comes from: a scenario file, or a campaign
// spec's draw (with its seed, shard, flight count and vehicle as
// rotorguard-campaign flies them). Exactly one of scenario_path and
// campaign_path is set.
struct ScenarioSource {
  std::string scenario_path, campaign_path;
  std::uint64_t seed = 1;
  std::string shard = "1/1";
  std::string vehicle;  // every flight on this vehicle file ("": the spec's)
  int flights = 0;      // 0: the spec's
  std::string fault_reaction;  // "": the spec's; else off, on or paired (the twins of a paired campaign fly too)
};
Scenario load_or_draw(const ScenarioSource& source);

}  // namespace rotorguard::scenario
