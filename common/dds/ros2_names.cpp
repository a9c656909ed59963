#include "dds/ros2_names.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <stdexcept>
#include <vector>

#include "dds/vehicle_filter.hpp"

namespace rotorguard::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;

constexpr const char* kRos2TypeScope = "rotorguard_msgs::msg::dds_::";
constexpr const char* kOwnScope = "rotorguard::";

std::vector<std::string> split_scope(const std::string& name) {
  std::vector<std::string> parts;
  std::size_t at = 0;
  for (std::size_t next; (next = name.find("::", at)) != std::string::npos; at = next + 2) {
    parts.push_back(name.substr(at, next - at));
  }
  parts.push_back(name.substr(at));
  return parts;
}

bool is_identifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

// vehicle_filter.cpp's factory knows rotorguard's type names: it is asked
// with those, for the same bytes (a twin's CDR is the keyed type's).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnon-virtual-dtor"
class Ros2VehicleFilterFactory final : public fdds::IContentFilterFactory {
 public:
  ReturnCode_t create_content_filter(const char*, const char* type_name, const fdds::TopicDataType* data_type,
                                     const char* filter_expression, const ParameterSeq& parameters,
                                     fdds::IContentFilter*& filter_instance) override {
    const std::string own = rotorguard_type_name(type_name);
    if (own.empty()) return ReturnCode_t::RETCODE_BAD_PARAMETER;
    return vehicle_filter_factory().create_content_filter(kVehicleFilterClass, own.c_str(), data_type,
                                                          filter_expression, parameters, filter_instance);
  }
  ReturnCode_t delete_content_filter(const char*, fdds::IContentFilter* filter_instance) override {
    return vehicle_filter_factory().delete_content_filter(kVehicleFilterClass, filter_instance);
  }
};
#pragma GCC diagnostic pop

}  // namespace

Ros2Names parse_ros2_names(const std::string& text, const std::string& origin) {
  if (text == "off") return Ros2Names::kOff;
  if (text == "also") return Ros2Names::kAlso;
  if (text == "only") return Ros2Names::kOnly;
  throw std::invalid_argument(origin + ": '" + text + "' is not off, also or only");
}

const char* to_string(Ros2Names names) noexcept {
  switch (names) {
    case Ros2Names::kAlso: return "also";
    case Ros2Names::kOnly: return "only";
    case Ros2Names::kOff: break;
  }
  return "off";
}

Ros2Names resolve_ros2_names(const std::string& text) {
  if (!text.empty()) return parse_ros2_names(text, "--ros2-names");
  const char* env = std::getenv(kRos2NamesVariable);
  if (!env || !*env) return Ros2Names::kOff;
  return parse_ros2_names(env, std::string("$") + kRos2NamesVariable);
}

std::string ros2_dds_topic(const std::string& name) { return "rt/" + name; }

std::string ros2_topic_error(const std::string& name) {
  const auto bad = [&](const std::string& why) { return "'/" + name + "' is not a ROS 2 topic name: " + why; };
  if (name.empty()) return bad("empty");
  for (const char c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '/')) {
      return bad(std::string("'") + c + "' (only letters, digits, '_' and '/')");
    }
  }
  std::size_t at = 0;
  while (at <= name.size()) {
    std::size_t end = name.find('/', at);
    if (end == std::string::npos) end = name.size();
    if (end == at) return bad("an empty token ('//', or '/' at an end)");
    if (std::isdigit(static_cast<unsigned char>(name[at]))) return bad("a token starts with a digit");
    at = end + 1;
  }
  return {};
}

std::string ros2_type_name(const std::string& dds_type) {
  const std::vector<std::string> parts = split_scope(dds_type);
  if (parts.size() == 2 && parts[0] == "rotorguard" && is_identifier(parts[1])) {
    return kRos2TypeScope + parts[1] + "_";
  }
  if (parts.size() == 4 && parts[1] == "msg" && parts[2] == "dds_" && is_identifier(parts[0]) &&
      is_identifier(parts[3]) && parts[3].back() == '_') {
    return dds_type;
  }
  throw std::invalid_argument("DDS type '" + dds_type +
                              "' has no ROS 2 name (only rotorguard::<Name>, as rotorguard_msgs/msg/<Name>, and "
                              "types that are ROS 2 types already)");
}

std::string rotorguard_type_name(const std::string& ros2_type) {
  const std::string scope = kRos2TypeScope;
  if (ros2_type.size() <= scope.size() + 1 || ros2_type.compare(0, scope.size(), scope) != 0 ||
      ros2_type.back() != '_') {
    return {};
  }
  const std::string name = ros2_type.substr(scope.size(), ros2_type.size() - scope.size() - 1);
  return is_identifier(name) ? kOwnScope + name : std::string();
}

void widen_for_keyless(fdds::HistoryQosPolicy& history, fdds::ResourceLimitsQosPolicy& limits) {
  if (history.kind == fdds::KEEP_LAST_HISTORY_QOS) {
    const std::int32_t instances = limits.max_instances > 0 ? limits.max_instances : kKeylessInstances;
    history.depth = std::max(history.depth, 1) * instances;
    limits.max_samples_per_instance = history.depth;
    if (limits.max_samples > 0) limits.max_samples = std::max(limits.max_samples, history.depth);
  } else {
    limits.max_samples_per_instance = limits.max_samples;  // 0: unbounded, as before
  }
}

fdds::IContentFilterFactory& ros2_vehicle_filter_factory() {
  static Ros2VehicleFilterFactory factory;
  return factory;
}

}  // namespace rotorguard::dds
