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
#include "px4_msgs/msg/ActuatorMotors.h"
#include "px4_msgs/msg/ActuatorMotorsPubSubTypes.h"
#include "px4_msgs/msg/SensorCombined.h"
#include "px4_msgs/msg/SensorCombinedPubSubTypes.h"
#include "px4_msgs/msg/VehicleImu.h"
#include "px4_msgs/msg/VehicleImuPubSubTypes.h"
#include "px4_msgs/msg/VehicleLandDetected.h"
#include "px4_msgs/msg/VehicleLandDetectedPubSubTypes.h"

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/NotEnoughMemoryException.h>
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

// A type whose releases appended fields: a sample of an older, shorter
// layout is read as far as it goes (the fields it lacks stay zero) when it
// holds at least `min_bytes` after the encapsulation, instead of being
// dropped whole as the generated type drops it.
template <class PubSub, class T, std::uint32_t min_bytes>
class PrefixTolerant final : public PubSub {
 public:
  PrefixTolerant() {
    this->auto_fill_type_object(false);
    this->auto_fill_type_information(false);
  }
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    T* m = static_cast<T*>(data);
    *m = T{};
    try {
      eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(payload->data), payload->length);
      eprosima::fastcdr::Cdr in(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
      in.read_encapsulation();
      payload->encapsulation = in.endianness() == eprosima::fastcdr::Cdr::BIG_ENDIANNESS ? CDR_BE : CDR_LE;
      m->deserialize(in);
    } catch (eprosima::fastcdr::exception::NotEnoughMemoryException&) {
      return payload->length >= 4 + min_bytes;  // what was read before the end stands
    }
    return true;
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
// timestamp (8 bytes) and freefall, ground_contact, maybe_landed, landed.
template <>
struct TypeTraits<px4_msgs::msg::dds_::VehicleLandDetected_> {
  using PubSub = PrefixTolerant<px4_msgs::msg::dds_::VehicleLandDetected_PubSubType,
                                px4_msgs::msg::dds_::VehicleLandDetected_, 12>;
};
template <>
struct TypeTraits<px4_msgs::msg::dds_::ActuatorMotors_> {
  using PubSub = ForeignType<px4_msgs::msg::dds_::ActuatorMotors_PubSubType>;
};
template <>
struct TypeTraits<sensor_msgs::msg::dds_::Imu_> {
  using PubSub = ForeignType<sensor_msgs::msg::dds_::Imu_PubSubType>;
};

}  // namespace rotorguard::dds
