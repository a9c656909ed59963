// The content filter behind a reader's share of the vehicles (VehicleSet):
// the filter class "ROTORGUARD_VEHICLES", whose expression is the set as
// VehicleSet::parse() reads it ("1-16,40"). Every rotorguard participant
// registers it, and each reader drops the other vehicles' samples as they
// arrive, reading only the key.
//
// Why not the DDS-SQL filter ("vehicle_id BETWEEN 1 AND 16", Fast DDS's
// built-in class): it needs every type's TypeObject (fastddsgen -typeobject,
// registered in every process) and evaluates each sample through a
// DynamicData built from it. This one reads the key from the serialized
// sample: vehicle_id is the first member of every type it filters (checked
// when the filter is made), a uint32 right after the 4-byte CDR encapsulation
// header. The lockstep batches (StateBatch, CommandBatch) are filtered alike
// on their first member, plant_id: each controller of a campaign decodes only
// its own plant's batches, not every pair's.
#pragma once

#include <fastdds/dds/topic/IContentFilterFactory.hpp>

namespace rotorguard::dds {

inline constexpr const char* kVehicleFilterClass = "ROTORGUARD_VEHICLES";

// The process's one factory (stateless apart from its filters).
eprosima::fastdds::dds::IContentFilterFactory& vehicle_filter_factory();

}  // namespace rotorguard::dds
