#include "dds/vehicle_filter.hpp"

#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/rtps/common/SerializedPayload.h>

#include <set>
#include <stdexcept>
#include <string>

#include "dds/vehicle_set.hpp"

namespace rotorguard::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;

// The types whose first member is `@key unsigned long vehicle_id` (idl/),
// and the lockstep batches, whose first is `@key unsigned long plant_id`: a
// controller reads its own plant's states, a plant its own commands.
const std::set<std::string>& vehicle_keyed_types() {
  static const std::set<std::string> types = {
      "rotorguard::ImuSample",    "rotorguard::GroundTruth",  "rotorguard::VehicleState",
      "rotorguard::MotorCommand", "rotorguard::Mission",      "rotorguard::Setpoint",
      "rotorguard::VehicleEvent", "rotorguard::FaultCommand", "rotorguard::GainCommand",
      "rotorguard::WindCommand",  "rotorguard::FlightInfo",   "rotorguard::Detection",
      "rotorguard::StateBatch",   "rotorguard::CommandBatch"};
  return types;
}

// Fast DDS's filter interfaces have no virtual destructor: a filter is deleted
// as itself (delete_content_filter), the factory never.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnon-virtual-dtor"
class VehicleFilter final : public fdds::IContentFilter {
 public:
  explicit VehicleFilter(VehicleSet set) : set_(std::move(set)) {}

  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo&, const GUID_t&) const override {
    if (payload.length < 8) return false;
    const unsigned char* b = payload.data;
    // Encapsulation: byte 1 is odd for little-endian representations.
    const bool little = (b[1] & 1) != 0;
    const std::uint32_t id = little ? std::uint32_t(b[4]) | std::uint32_t(b[5]) << 8 | std::uint32_t(b[6]) << 16 |
                                          std::uint32_t(b[7]) << 24
                                    : std::uint32_t(b[7]) | std::uint32_t(b[6]) << 8 | std::uint32_t(b[5]) << 16 |
                                          std::uint32_t(b[4]) << 24;
    return set_.contains(id);
  }

 private:
  VehicleSet set_;
};

class VehicleFilterFactory final : public fdds::IContentFilterFactory {
 public:
  ReturnCode_t create_content_filter(const char*, const char* type_name, const fdds::TopicDataType*,
                                     const char* filter_expression, const ParameterSeq&,
                                     fdds::IContentFilter*& filter_instance) override {
    if (!vehicle_keyed_types().count(type_name)) return ReturnCode_t::RETCODE_BAD_PARAMETER;
    // An update without a new expression keeps the filter as it is.
    if (filter_expression == nullptr) {
      return filter_instance ? ReturnCode_t::RETCODE_OK : ReturnCode_t::RETCODE_BAD_PARAMETER;
    }
    try {
      auto* next = new VehicleFilter(VehicleSet::parse(filter_expression, "vehicle filter"));
      delete static_cast<VehicleFilter*>(filter_instance);
      filter_instance = next;
      return ReturnCode_t::RETCODE_OK;
    } catch (const std::exception&) {
      return ReturnCode_t::RETCODE_BAD_PARAMETER;
    }
  }

  ReturnCode_t delete_content_filter(const char*, fdds::IContentFilter* filter_instance) override {
    delete static_cast<VehicleFilter*>(filter_instance);
    return ReturnCode_t::RETCODE_OK;
  }
};

#pragma GCC diagnostic pop

}  // namespace

fdds::IContentFilterFactory& vehicle_filter_factory() {
  static VehicleFilterFactory factory;
  return factory;
}

}  // namespace rotorguard::dds
