// The files rotorguard-campaign writes for the services of one campaign: one plant
// YAML and one controller YAML per plant group. The fault injector draws the same
// flights itself (rotorguard-fault-injector --campaign SPEC --seed N).
#pragma once

#include <string>
#include <vector>

#include "scenario/campaign.hpp"

namespace rotorguard::campaign {

struct PlantGroup {
  std::uint32_t plant_id = 1;                        // rotorguard-plant/controller --plant-id
  std::vector<scenario::FlightPlan> flights;
};

// Splits the flights into plants of at most vehicles_per_plant each.
std::vector<PlantGroup> group_flights(const std::vector<scenario::FlightPlan>& flights,
                                      std::size_t vehicles_per_plant);

// YAML documents for rotorguard-plant --config and rotorguard-controller --config.
// vehicle_dir: where the flights' drawn vehicles (FlightPlan::vehicle) are
// written as vehicle-<id>.yaml (write_vehicle_files), which both name.
std::string plant_yaml(const scenario::CampaignSpec& spec, const PlantGroup& group, std::uint64_t seed,
                       const std::string& vehicle_dir = {});
std::string controller_yaml(const scenario::CampaignSpec& spec, const PlantGroup& group,
                            const std::string& vehicle_dir = {});
// The ids of the flights whose controller reacts (FlightPlan::reacts) as a
// vehicle set's text ("1-40,45"; dds::VehicleSet::parse); empty when none does.
std::string reacting_vehicles(const std::vector<scenario::FlightPlan>& flights);
// The drawn vehicle's file of a flight, in vehicle_dir.
std::string vehicle_file(const std::string& vehicle_dir, std::uint32_t vehicle_id);
// Writes the group's drawn vehicles' files (none without a family).
void write_vehicle_files(const PlantGroup& group, const std::string& vehicle_dir);

}  // namespace rotorguard::campaign
