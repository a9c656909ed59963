// Binds the foreign sample types (idl/foreign/, rotorguard_foreign_idl) to
// the participant templates (rotorguard's own, FaultStatus included, are
// bound in dds/types.hpp). The foreign types go into
// discovery without a TypeObject or TypeInformation, as the uXRCE-DDS agent's
// and rmw's writers do, so that Fast DDS matches them by topic and type name
// alone (EDP's fallback): the wire's XCDR1 layout is the contract, and a
// writer from another DDS (Cyclone's idlc, whose type identifiers would never
// equal Fast DDS's) still matches.
#pragma once

#include "dds/participant.hpp"
#include "px4_msgs/msg/SensorCombined.h"
#include "px4_msgs/msg/SensorCombinedPubSubTypes.h"
#include "px4_msgs/msg/VehicleImu.h"
#include "px4_msgs/msg/VehicleImuPubSubTypes.h"
#include "sensor_msgs/msg/Imu.h"
#include "sensor_msgs/msg/ImuPubSubTypes.h"

namespace rotorguard::dds {

template <class PubSub>
class ForeignType final : public PubSub {
 public:
  ForeignType() {
    this->auto_fill_type_object(false);
    this->auto_fill_type_information(false);
  }
};

template <>
struct TypeTraits<px4_msgs::msg::dds_::SensorCombined_> {
  using PubSub = ForeignType<px4_msgs::msg::dds_::SensorCombined_PubSubType>;
};
template <>
struct TypeTraits<px4_msgs::msg::dds_::VehicleImu_> {
  using PubSub = ForeignType<px4_msgs::msg::dds_::VehicleImu_PubSubType>;
};
template <>
struct TypeTraits<sensor_msgs::msg::dds_::Imu_> {
  using PubSub = ForeignType<sensor_msgs::msg::dds_::Imu_PubSubType>;
};

}  // namespace rotorguard::dds
