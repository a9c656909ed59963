// libFuzzer target: every sample decoder, on arbitrary bytes as they would
// arrive from the network: rotorguard's own types and the other systems'
// (PX4's sensor_combined, vehicle_imu, vehicle_land_detected read as a
// prefix, actuator_motors; AP_DDS's sensor_msgs Imu), as the inference
// service's foreign readers decode them. The first byte picks the type; the rest is
// the serialized payload (CDR encapsulation and all), which Fast DDS's type
// support decodes as a reader does (PubSubType::deserialize), and the
// vehicle filter of the shared-work readers (dds/vehicle_filter.hpp)
// evaluates first. A bad payload must be refused (false), never crash.
#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>
#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstdint>
#include <cstring>
#include <exception>

#include "dds/types.hpp"
#include "dds/vehicle_filter.hpp"
#include "dds/foreign_types.hpp"

namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::SerializedPayload_t;

// The shared-work readers' filter (1-16,40) on an ImuSample topic, as a
// reader runs it on every arriving payload before decoding it.
void filter(const SerializedPayload_t& payload) {
  static fdds::IContentFilter* filter = [] {
    fdds::IContentFilter* f = nullptr;
    fdds::LoanableSequence<const char*> none;
    if (rotorguard::dds::vehicle_filter_factory().create_content_filter(
            rotorguard::dds::kVehicleFilterClass, "rotorguard::ImuSample", nullptr, "1-16,40", none, f) !=
        eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      std::abort();
    }
    return f;
  }();
  filter->evaluate(payload, fdds::IContentFilter::FilterSampleInfo{}, eprosima::fastrtps::rtps::GUID_t{});
}

template <class T>
void decode(SerializedPayload_t& payload) {
  typename rotorguard::dds::TypeTraits<T>::PubSub type;
  T sample;
  type.deserialize(&payload, &sample);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  std::memcpy(payload.data, data + 1, size - 1);
  payload.length = static_cast<std::uint32_t>(size - 1);
  try {
    switch (data[0] % 25) {
      case 0: decode<rotorguard::ImuSample>(payload); break;
      case 1: decode<rotorguard::ImuBatch>(payload); break;
      case 2: decode<rotorguard::VehicleState>(payload); break;
      case 3: decode<rotorguard::MotorCommand>(payload); break;
      case 4: decode<rotorguard::Mission>(payload); break;
      case 5: decode<rotorguard::Setpoint>(payload); break;
      case 6: decode<rotorguard::VehicleEvent>(payload); break;
      case 7: decode<rotorguard::StateBatch>(payload); break;
      case 8: decode<rotorguard::GroundTruth>(payload); break;
      case 9: decode<rotorguard::FaultCommand>(payload); break;
      case 10: decode<rotorguard::GainCommand>(payload); break;
      case 11: decode<rotorguard::CommandBatch>(payload); break;
      case 12: decode<rotorguard::RecordBatch>(payload); break;
      case 13: decode<rotorguard::FlightInfo>(payload); break;
      case 14: decode<rotorguard::WindCommand>(payload); break;
      case 15: decode<rotorguard::ScenarioManifest>(payload); break;
      case 16: decode<rotorguard::Detection>(payload); break;
      case 17: decode<rotorguard::InferenceHealth>(payload); break;
      case 20: decode<px4_msgs::msg::dds_::SensorCombined_>(payload); break;
      case 21: decode<px4_msgs::msg::dds_::VehicleImu_>(payload); break;
      case 22: decode<px4_msgs::msg::dds_::VehicleLandDetected_>(payload); break;
      case 23: decode<sensor_msgs::msg::dds_::Imu_>(payload); break;
      case 24: decode<px4_msgs::msg::dds_::ActuatorMotors_>(payload); break;
      default: filter(payload); break;  // 18, 19
    }
  } catch (const std::exception&) {
    // Fast CDR's own refusal of a short buffer: a decoder may throw, the
    // reader (Fast DDS) turns it into a refused sample
  }
  return 0;
}
