#include "dds/participant.hpp"

#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <spdlog/spdlog.h>
#include <sys/statvfs.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <optional>
#include <thread>

#include "dds/vehicle_filter.hpp"
#include "util/app.hpp"

namespace rotorguard::dds {
namespace {

// Fast DDS 2.x's own profile files first (./DEFAULT_FASTRTPS_PROFILES.xml and
// $FASTRTPS_DEFAULT_PROFILES_FILE, which the factory loads itself), then the
// service's --dds-profiles file, then the shipped readers' and writers' QoS
// (config/dds/rotorguard.xml), and the one-host participant
// (config/dds/one-host.xml) unless a file before defined the participant.
void load_profiles(const std::string& requested) {
  static std::mutex mu;
  static std::optional<std::string> loaded;
  std::lock_guard<std::mutex> lock(mu);
  if (loaded) {
    if (*loaded != requested) {
      throw std::runtime_error("Fast DDS profiles of this process were loaded from '" + *loaded +
                               "', not '" + requested + "'");
    }
    return;
  }
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  factory->load_profiles();
  const auto load = [&](const std::string& file, const std::string& why) {
    if (factory->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("cannot load Fast DDS profiles from '" + file + "' (" + why + ")");
    }
  };
  if (!requested.empty()) load(util::resolve_shipped(requested), "--dds-profiles");
  load(util::resolve_shipped("config/dds/rotorguard.xml"),
       "the readers' and writers' QoS; a file loaded before it must not define profiles of the same names");
  eprosima::fastrtps::ParticipantAttributes attributes;
  if (eprosima::fastrtps::xmlparser::XMLProfileManager::fillParticipantAttributes(profile::kParticipant, attributes,
                                                                                  false) !=
      eprosima::fastrtps::xmlparser::XMLP_ret::XML_OK) {
    load(util::resolve_shipped("config/dds/one-host.xml"), "the participant on one host");
  }
  loaded = requested;
}

// Fast DDS's shared-memory transport maps its segment from /dev/shm, and its
// data sharing a pool per writer sized by the writer's history (83 MB for a
// keep-all stream writer), and touches their pages as it sends: on a tmpfs
// that fills up (a container's default is 64 MB) a touched page is a SIGBUS,
// not an error. The profiles bound both (config/dds/one-host.xml,
// rotorguard.xml); where /dev/shm has less than kShmFreeBytes free even so, a
// participant talks UDP alone, as it would to another host, with data
// sharing off, saying so once per process.
constexpr std::uint64_t kShmFreeBytes = 24ull << 20;

// False when it took shared memory out of the participant's transports.
bool drop_shm_without_room(fdds::DomainParticipantQos& qos) {
  auto& transports = qos.transport().user_transports;
  const auto is_shm = [](const auto& t) {
    return dynamic_cast<const eprosima::fastdds::rtps::SharedMemTransportDescriptor*>(t.get()) != nullptr;
  };
  const auto shm = std::count_if(transports.begin(), transports.end(), is_shm);
  // No shared memory to drop, or nothing else to talk over (a profile of
  // shared memory alone is the user's choice: kept).
  if (shm == 0 || shm == static_cast<long>(transports.size())) return true;
  struct statvfs fs {};
  const bool known = ::statvfs("/dev/shm", &fs) == 0;
  const std::uint64_t free_bytes = known ? std::uint64_t(fs.f_bavail) * fs.f_frsize : 0;
  if (known && free_bytes >= kShmFreeBytes) return true;
  transports.erase(std::remove_if(transports.begin(), transports.end(), is_shm), transports.end());
  static std::once_flag told;
  std::call_once(told, [&] {
    spdlog::warn("/dev/shm {}: DDS over UDP only, not shared memory ({} MB free needed; a container: docker run "
                 "--shm-size=256m)",
                 known ? fmt::format("has {:.1f} MB free", double(free_bytes) / 1048576.0) : std::string("is missing"),
                 kShmFreeBytes >> 20);
  });
  return false;
}

}  // namespace

std::string default_topic_prefix() {
  const char* env = std::getenv(kTopicPrefixVariable);
  if (!env || !*env) return kDefaultTopicPrefix;
  const std::string error = topic_prefix_error(env);
  if (!error.empty()) throw std::invalid_argument(std::string("$") + kTopicPrefixVariable + ": " + error);
  return env;
}

std::string resolve_topic_prefix(const std::string& requested, const std::string& origin) {
  if (requested.empty()) return default_topic_prefix();
  const std::string error = topic_prefix_error(requested);
  if (!error.empty()) throw std::invalid_argument(origin + ": " + error);
  return requested;
}

int default_domain_id() {
  const char* env = std::getenv("ROTORGUARD_DOMAIN_ID");
  if (!env || !*env) return 0;
  char* end = nullptr;
  const long v = std::strtol(env, &end, 10);
  if (*end != '\0' || v < 0 || v > 232) {
    throw std::runtime_error(std::string("ROTORGUARD_DOMAIN_ID='") + env + "' is not a domain id in 0..232");
  }
  return static_cast<int>(v);
}

std::vector<std::pair<std::string, std::string>> security_properties(const std::string& dir,
                                                                     const std::string& identity) {
  const std::filesystem::path d = std::filesystem::absolute(dir);
  const auto file = [&](const std::string& name) {
    const std::filesystem::path f = d / name;
    if (!std::filesystem::is_regular_file(f)) {
      throw std::runtime_error("DDS Security: no " + f.string() + " (identity '" + identity +
                               "'; deploy/security/make_pki.sh makes a directory of them, --identity picks another)");
    }
    return "file://" + f.string();  // Fast DDS wants file:// and the path
  };
  const std::string ca = file("ca.cert.pem");
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", ca},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", file(identity + ".cert.pem")},
      {"dds.sec.auth.builtin.PKI-DH.private_key", file(identity + ".key.pem")},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", ca},
      {"dds.sec.access.builtin.Access-Permissions.governance", file("governance.p7s")},
      {"dds.sec.access.builtin.Access-Permissions.permissions", file(identity + ".permissions.p7s")},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
}

void add_dds_options(CLI::App& app, ParticipantOptions& options) {
  options.domain_id = -1;
  app.add_option("--domain", options.domain_id, "DDS domain id (default $ROTORGUARD_DOMAIN_ID or 0)")
      ->check(CLI::Range(0, 232));
  app.add_option("--topic-prefix", options.topic_prefix,
                 std::string("Prefix of every topic name (default $") + kTopicPrefixVariable + " or " +
                     kDefaultTopicPrefix + ")");
  app.add_option("--dds-profiles", options.profiles_file,
                 "Fast DDS XML profiles loaded besides $FASTRTPS_DEFAULT_PROFILES_FILE, e.g. config/dds/multi-host.xml "
                 "or discovery-server.xml: the participant profile 'rotorguard_participant' (default: "
                 "config/dds/one-host.xml); the readers' and writers' QoS are config/dds/rotorguard.xml's");
  app.add_option("--security", options.security_dir,
                 std::string("DDS Security with the certificates, governance and permissions in this directory "
                             "(deploy/security/make_pki.sh): peers authenticate (PKI-DH), each topic's writers and "
                             "readers are checked against the signed permissions, and the data are encrypted. "
                             "Default $") +
                     kSecurityDirVariable + "; empty: off");
  app.add_option("--identity", options.identity,
                 "The identity in --security's directory (NAME.cert.pem, NAME.key.pem, NAME.permissions.p7s); "
                 "default: this program's (plant, controller, fault-injector, recorder, inference, monitor, echo)");
  app.add_option("--ros2-names", options.ros2_names,
                 std::string("Topics also (or only) under their ROS 2 names, for ROS 2 tools with the package "
                             "ros2/rotorguard_msgs built: DDS topic rt/<prefix><stream> (ROS 2 topic "
                             "/<prefix><stream>) of keyless type rotorguard_msgs::msg::dds_::<Type>_. also: "
                             "writers publish under both names, readers read rotorguard's own; only: writers and "
                             "readers use the ROS 2 names alone (every process of a fleet then needs only, or "
                             "writers also). Default $") +
                     kRos2NamesVariable + " or off")
      ->check(CLI::IsMember({"off", "also", "only"}));
}

void resolve_domain(ParticipantOptions& options) {
  if (options.domain_id < 0) options.domain_id = default_domain_id();
  options.topic_prefix = resolve_topic_prefix(options.topic_prefix);
  const Ros2Names names = resolve_ros2_names(options.ros2_names);
  options.ros2_names = to_string(names);
  if (names != Ros2Names::kOff) {
    // Every stream name is a ROS 2 name: the prefix decides (checked with a token after it).
    const std::string error = ros2_topic_error(options.topic_prefix + "x");
    if (!error.empty()) {
      throw std::invalid_argument("--ros2-names " + options.ros2_names + ": the topic prefix '" +
                                  options.topic_prefix + "' cannot be part of a ROS 2 name (" + error + ")");
    }
  }
}

void add_vehicle_options(CLI::App& app, VehicleShareOptions& options, const std::string& what) {
  app.add_option("--vehicles", options.vehicles,
                 "The vehicle ids " + what + " (the others' samples are never sent to it): all, or ids and ranges "
                 "such as 0-15,32")
      ->capture_default_str();
  app.add_option("--share", options.share,
                 "I/N: only the I-th (from 0) of N equal parts of --vehicles, in id order (N instances, one per share, "
                 "handle every vehicle once)");
}

VehicleSet resolve_vehicles(const VehicleShareOptions& options) {
  const VehicleSet set = VehicleSet::parse(options.vehicles, "--vehicles");
  if (options.share.empty()) return set;
  const auto [index, count] = VehicleSet::parse_share(options.share, "--share");
  return set.share(index, count, "--share");
}

Participant::Participant(const ParticipantOptions& options)
    : domain_id_(options.domain_id),
      prefix_(resolve_topic_prefix(options.topic_prefix)),
      ros2_names_(resolve_ros2_names(options.ros2_names)) {
  load_profiles(options.profiles_file);
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(profile::kParticipant, qos) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error(std::string("Fast DDS profile '") + profile::kParticipant + "' not found");
  }
  qos.name(options.name);
  shm_ = drop_shm_without_room(qos);
  std::string security_dir = options.security_dir;
  if (security_dir.empty()) {
    if (const char* env = std::getenv(kSecurityDirVariable)) security_dir = env;
  }
  if (!security_dir.empty()) {
    std::string identity = options.identity;
    if (identity.empty()) {
      identity = options.name;
      if (identity.rfind("rotorguard-", 0) == 0) identity.erase(0, std::string("rotorguard-").size());
    }
    for (auto& [name, value] : security_properties(security_dir, identity)) {
      qos.properties().properties().emplace_back(name, value);
    }
  }
  // The listener only learns the peers' names: no status of its own (the
  // readers and writers have their listeners).
  peers_.follow_writers(options.on_writer_discovered);
  participant_ = factory->create_participant(domain_id_, qos, &peers_, fdds::StatusMask::none());
  if (!participant_) {
    throw std::runtime_error("cannot create DDS participant on domain " + std::to_string(domain_id_) +
                             (security_dir.empty() ? std::string()
                                                   : " with DDS Security from " + security_dir +
                                                         " (a certificate, key, governance or permissions file that "
                                                         "does not verify against ca.cert.pem, or a domain the "
                                                         "permissions do not grant; Fast DDS's log says which)"));
  }
  try {
    if (participant_->register_content_filter_factory(kVehicleFilterClass, &vehicle_filter_factory()) !=
        ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error(std::string("cannot register the content filter class ") + kVehicleFilterClass);
    }
    if (ros2_names_ == Ros2Names::kOnly &&
        participant_->register_content_filter_factory(kRos2VehicleFilterClass, &ros2_vehicle_filter_factory()) !=
            ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error(std::string("cannot register the content filter class ") + kRos2VehicleFilterClass);
    }
    publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (!publisher_ || !subscriber_) throw std::runtime_error("cannot create DDS publisher/subscriber");
  } catch (...) {
    // No destructor runs for a constructor that throws: the participant (and
    // its listener, peers_, about to go) must not outlive this.
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    participant_ = nullptr;
    throw;
  }
}

Participant::~Participant() {
  if (!participant_) return;
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

void Participant::Peers::on_participant_discovery(fdds::DomainParticipant*,
                                                  eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) {
  std::lock_guard<std::mutex> lock(mu_);
  names_[info.info.m_guid.guidPrefix] = info.info.m_participantName.to_string();
}

std::string Participant::Peers::name(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) const {
  std::lock_guard<std::mutex> lock(mu_);
  const auto it = names_.find(prefix);
  return it == names_.end() ? "?" : it->second;
}

std::string Participant::peer_name(const fdds::InstanceHandle_t& writer) const {
  eprosima::fastrtps::rtps::GUID_t guid;
  eprosima::fastrtps::rtps::iHandle2GUID(guid, writer);
  return peers_.name(guid.guidPrefix);
}

std::string Participant::ros2_topic_checked(const char* stream_name) const {
  const std::string name = topic_name(stream_name);
  const std::string error = ros2_topic_error(name);
  if (!error.empty()) throw std::invalid_argument("--ros2-names " + std::string(to_string(ros2_names_)) + ": " + error);
  return ros2_dds_topic(name);
}

fdds::Topic* Participant::register_topic(const std::string& name, fdds::TypeSupport type) {
  if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("cannot register DDS type " + type.get_type_name());
  }
  fdds::Topic* t = participant_->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (!t) throw std::runtime_error("cannot create DDS topic " + name);
  topics_[name] = t;
  return t;
}

fdds::DataWriter* Participant::create_writer(fdds::Topic* topic, const char* qos_profile,
                                             fdds::DataWriterListener* listener, bool keyless_twin) {
  fdds::DataWriterQos qos;
  if (publisher_->get_datawriter_qos_from_profile(qos_profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("cannot create DDS writer on " + topic->get_name() + ": no profile '" + qos_profile + "'");
  }
  if (keyless_twin) widen_for_keyless(qos.history(), qos.resource_limits());
  // Readers' content filters (a share of the vehicles) are evaluated by the
  // readers: with Fast DDS 2.9 evaluating them on the writer's side, a lockstep
  // plant of 32 vehicles with two filtered IMU readers ran at 0.1x real time
  // (its writes waiting), against 0.7x when each reader filters what arrives.
  // The same for the lockstep batches (plant_id): filtered by their writers, a
  // campaign of two 440-vehicle plants stalled at its third step.
  qos.writer_resource_limits().reader_filters_allocation = {0, 0, 0};
  if (!shm_) qos.data_sharing().off();
  fdds::DataWriter* w = publisher_->create_datawriter(topic, qos, listener);
  if (!w) {
    throw std::runtime_error("cannot create DDS writer on " + topic->get_name() + " with profile '" +
                             qos_profile + "'");
  }
  return w;
}

fdds::TopicDescription* Participant::filtered(fdds::Topic* topic, const VehicleSet& vehicles, bool keyless_twin) {
  if (vehicles.all()) return topic;
  const std::string name = topic->get_name() + "/vehicles-" + std::to_string(++filtered_topics_);
  fdds::ContentFilteredTopic* t = participant_->create_contentfilteredtopic(
      name, topic, vehicles.text(), {}, keyless_twin ? kRos2VehicleFilterClass : kVehicleFilterClass);
  if (!t) {
    throw std::runtime_error("cannot create the content-filtered topic " + name + " (vehicles " + vehicles.text() +
                             ")");
  }
  return t;
}

fdds::DataReader* Participant::create_reader(fdds::TopicDescription* topic, const char* qos_profile,
                                             fdds::DataReaderListener* listener, bool keyless_twin) {
  fdds::DataReaderQos qos;
  if (subscriber_->get_datareader_qos_from_profile(qos_profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("cannot create DDS reader on " + topic->get_name() + ": no profile '" + qos_profile + "'");
  }
  if (keyless_twin) widen_for_keyless(qos.history(), qos.resource_limits());
  if (!shm_) qos.data_sharing().off();
  fdds::DataReader* r = subscriber_->create_datareader(topic, qos, listener);
  if (!r) {
    throw std::runtime_error("cannot create DDS reader on " + topic->get_name() + " with profile '" +
                             qos_profile + "'");
  }
  return r;
}

void Participant::Peers::on_publisher_discovery(fdds::DomainParticipant*,
                                                eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) {
  if (!on_writer_ || info.status != eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERED_WRITER) return;
  on_writer_(DiscoveredWriter{info.info.topicName().to_string(), info.info.typeName().to_string()});
}

fdds::DataReader* Participant::create_absolute_reader(fdds::Topic* topic, const char* qos_profile,
                                                      fdds::DataReaderListener* listener) {
  fdds::DataReader* r = subscriber_->create_datareader_with_profile(topic, qos_profile, listener);
  if (!r) {
    throw std::runtime_error("cannot create DDS reader on " + topic->get_name() + " (" + topic->get_type_name() +
                             ") with profile '" + qos_profile + "'");
  }
  return r;
}

fdds::DataWriter* Participant::create_absolute_writer(fdds::Topic* topic, const char* qos_profile) {
  fdds::DataWriter* w = publisher_->create_datawriter_with_profile(topic, qos_profile, nullptr);
  if (!w) {
    throw std::runtime_error("cannot create DDS writer on " + topic->get_name() + " (" + topic->get_type_name() +
                             ") with profile '" + qos_profile + "'");
  }
  return w;
}

bool wait_until(const std::function<bool()>& pred, std::chrono::milliseconds timeout,
                const std::atomic<bool>* abort) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (abort && abort->load()) return false;
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

bool wait_saying(const char* what, const std::function<bool()>& pred, std::chrono::milliseconds timeout,
                 const std::atomic<bool>& stop, const std::function<void()>& on_slice,
                 std::chrono::milliseconds slice) {
  slice = std::max(slice, std::chrono::milliseconds(1));
  for (std::chrono::milliseconds waited{0}; waited < timeout && !stop.load(); waited += slice) {
    if (wait_until(pred, std::min(slice, timeout - waited), &stop)) return true;
    if (waited + slice < timeout && !stop.load()) {
      spdlog::warn("still waiting for {} after {:.3g} s", what,
                   std::chrono::duration<double>(waited + slice).count());
      if (on_slice) on_slice();
    }
  }
  return pred();
}

}  // namespace rotorguard::dds
