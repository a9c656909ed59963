// ROS 2 names for rotorguard's topics (--ros2-names also|only,
// $ROTORGUARD_ROS2_NAMES), so that `ros2 topic echo /rotorguard/detection`
// shows rotorguard's samples once the package ros2/rotorguard_msgs (generated
// from idl/ by rotorguard-ros2-msgs) is built in a colcon workspace.
//
// What ROS 2 does on DDS (rmw_fastrtps, rmw_cyclonedds; ROS 2 design article
// "Topic and Service name mapping to DDS"): topic /x is DDS topic "rt/x", and
// message pkg/msg/Type is DDS type "pkg::msg::dds_::Type_", without a key
// (ROS 2 messages have none). Fast DDS does not match a keyed writer with a
// keyless reader of the same topic, so a ROS-named twin must be keyless itself.
//
// The twin needs no converter: rotorguard_msgs has the IDL's fields in the
// IDL's order with the same CDR types (an enum is a uint32 on the wire), so a
// sample serialises to the same bytes under either name. The twin's type is
// the generated PubSubType with the ROS name and no key; the same sample
// objects are written to both writers.
#pragma once

#include <fastdds/dds/core/policy/QosPolicies.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>

#include <string>
#include <type_traits>

namespace rotorguard::dds {

// Which names a process's topics go by.
enum class Ros2Names {
  kOff,   // rotorguard's own names only ("rotorguard/imu", type rotorguard::ImuSample, keyed)
  kAlso,  // both: every writer also publishes under the ROS 2 name; readers read the own names
  kOnly,  // ROS 2 names only, readers included, so that a fleet all started so works as one
};

inline constexpr const char* kRos2NamesVariable = "ROTORGUARD_ROS2_NAMES";
inline constexpr const char* kRos2Package = "rotorguard_msgs";
// Content filter class of readers' vehicle shares on ROS-named (keyless)
// topics: vehicle_filter.hpp's filter, under the ROS type names.
inline constexpr const char* kRos2VehicleFilterClass = "ROTORGUARD_VEHICLES_ROS2";

// "off", "also" or "only"; throws std::invalid_argument naming `origin` otherwise.
Ros2Names parse_ros2_names(const std::string& text, const std::string& origin);
const char* to_string(Ros2Names names) noexcept;
// `text` if not empty, else $ROTORGUARD_ROS2_NAMES, else off. Throws as
// parse_ros2_names() does, naming --ros2-names or the variable.
Ros2Names resolve_ros2_names(const std::string& text);

// "rt/" + name: the DDS topic of ROS 2 topic "/" + name.
std::string ros2_dds_topic(const std::string& name);
// Empty when "/" + name is a valid ROS 2 topic name (rmw's rules: letters,
// digits, '_' and '/'; no empty token, no token starting with a digit), else
// what is wrong.
std::string ros2_topic_error(const std::string& name);

// The DDS type a ROS 2 node has for the same samples: "rotorguard::ImuSample"
// -> "rotorguard_msgs::msg::dds_::ImuSample_"; a name that is a ROS 2 type
// already ("px4_msgs::msg::dds_::X_") is its own. Throws std::invalid_argument
// for any other.
std::string ros2_type_name(const std::string& dds_type);
// The inverse for rotorguard's types: "rotorguard_msgs::msg::dds_::ImuSample_"
// -> "rotorguard::ImuSample"; empty for any other name.
std::string rotorguard_type_name(const std::string& ros2_type);

// The generated PubSubType under its ROS 2 name, keyless. No TypeObject or
// TypeInformation goes with it into discovery: the process has none
// registered under the ROS name (and would only have the keyed type's, whose
// type identifier a ROS reader's would not equal), so Fast DDS matches it by
// type name alone (EDP::checkTypeValidation's fallback), as rmw_fastrtps's
// own type support does.
template <class PubSub>
class Ros2TwinType final : public PubSub {
  static_assert(!std::is_final_v<PubSub>,
                "a ROS-named twin derives from the type's PubSubType (TypeTraits<T>::PubSub), which must not be final");

 public:
  Ros2TwinType() {
    this->setName(ros2_type_name(this->getName()).c_str());
    this->m_isGetKeyDefined = false;
    this->auto_fill_type_object(false);
    this->auto_fill_type_information(false);
  }
};

// A keyed topic's history is per vehicle (instance); a keyless twin has one
// for them all. So that the twin keeps, and a late joiner of a latched twin
// gets, what the keyed topic would for up to kKeylessInstances vehicles (or
// the profile's max_instances), a keep-last depth is multiplied by that many,
// and a keep-all history's per-instance bound becomes its total (max_samples).
inline constexpr int kKeylessInstances = 256;
void widen_for_keyless(eprosima::fastdds::dds::HistoryQosPolicy& history,
                       eprosima::fastdds::dds::ResourceLimitsQosPolicy& limits);

// The factory of kRos2VehicleFilterClass (the process's one).
eprosima::fastdds::dds::IContentFilterFactory& ros2_vehicle_filter_factory();

}  // namespace rotorguard::dds
