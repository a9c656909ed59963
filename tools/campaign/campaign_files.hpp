// The files rotorguard-campaign writes for the services of one campaign: one plant
// YAML and one controller YAML per plant group. The fault injector draws the same
// flights itself (rotorguard-fault-injector --campaign SPEC --seed N).
#pragma once

#include <string>
#include <vector>

#include "fault_injector/campaign.hpp"

namespace rotorguard::campaign {

struct PlantGroup {
  std::uint32_t plant_id = 1;                        // rotorguard-plant/controller --plant-id
  std::vector<fault_injector::FlightPlan> flights;
};

// Splits the flights into plants of at most vehicles_per_plant each.
std::vector<PlantGroup> group_flights(const std::vector<fault_injector::FlightPlan>& flights,
                                      std::size_t vehicles_per_plant);

// YAML documents for rotorguard-plant --config and rotorguard-controller --config.
std::string plant_yaml(const fault_injector::CampaignSpec& spec, const PlantGroup& group, std::uint64_t seed);
std::string controller_yaml(const fault_injector::CampaignSpec& spec, const PlantGroup& group);

}  // namespace rotorguard::campaign
