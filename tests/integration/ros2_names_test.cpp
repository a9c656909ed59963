// Topics under ROS 2 names (--ros2-names, $ROTORGUARD_ROS2_NAMES) with real
// processes over Fast DDS: a lockstep rotorguard-plant and
// rotorguard-controller fly two vehicles while this process subscribes as a
// ROS 2 node would: topic rt/rotorguard/<stream>, type
// rotorguard_msgs::msg::dds_::<Name>_ (keyless), compiled by fastddsgen from
// the DDS IDL that rotorguard-ros2-msgs --dds-idl derives from the committed
// ros2/rotorguard_msgs/msg/*.msg (the way rosidl does), with its TypeObjects
// registered so that it announces TypeInformation as a typed reader does.
//
// With also, every ROS-named topic carries the same samples as the plain one,
// byte for byte and in order (imu, state, ground_truth; vehicle_event and
// record/flight latched; and the fault status, from a writer in this
// process). With only (set by the environment variable, as a launch file
// does for every process), the plain names carry nothing, and the
// fleet still flies, since its readers use the ROS 2 names too: the same IMU
// stream, bit for bit.
#include <gtest/gtest.h>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastrtps/types/TypeObjectFactory.h>

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "Imu.h"
#include "ImuPubSubTypes.h"
#include "GroundTruth.h"
#include "GroundTruthPubSubTypes.h"
#include "Record.h"
#include "RecordPubSubTypes.h"
#include "VehicleEvent.h"
#include "VehicleEventPubSubTypes.h"
#include "VehicleState.h"
#include "VehicleStatePubSubTypes.h"
#include "dds/types.hpp"
#include "process.hpp"
#include "rotorguard_msgs.h"
#include "rotorguard_msgsPubSubTypes.h"
#include "rotorguard_msgsTypeObject.h"
#include "run_configs.hpp"
#include "shm_clean.hpp"

namespace rotorguard::testing {
namespace {

namespace fdds = eprosima::fastdds::dds;
namespace ros = rotorguard_msgs::msg::dds_;
using Bytes = std::vector<unsigned char>;

// What one reader took: each sample serialised again by its own type support
// (so that a rotorguard and a ROS 2 sample compare as CDR bytes), in order.
class Capture : public fdds::DataReaderListener {
 public:
  explicit Capture(fdds::TopicDataType* type) : type_(type) {}
  void on_data_available(fdds::DataReader* reader) override {
    void* sample = type_->createData();
    fdds::SampleInfo info;
    while (reader->take_next_sample(sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      eprosima::fastrtps::rtps::SerializedPayload_t p(type_->getSerializedSizeProvider(sample)());
      const bool ok = type_->serialize(sample, &p);
      std::lock_guard<std::mutex> l(mu_);
      if (ok) samples_.emplace_back(p.data, p.data + p.length);
      if (info.instance_handle.isDefined()) ++keyed_;
    }
    type_->deleteData(sample);
  }
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& st) override {
    std::lock_guard<std::mutex> l(mu_);
    if (st.current_count_change > 0) ++ever_matched_;
  }
  std::vector<Bytes> samples() const {
    std::lock_guard<std::mutex> l(mu_);
    return samples_;
  }
  int ever_matched() const {
    std::lock_guard<std::mutex> l(mu_);
    return ever_matched_;
  }
  int keyed() const {
    std::lock_guard<std::mutex> l(mu_);
    return keyed_;
  }

 private:
  fdds::TopicDataType* type_;
  mutable std::mutex mu_;
  std::vector<Bytes> samples_;
  int ever_matched_ = 0;
  int keyed_ = 0;
};

// One process-wide participant with a reliable keep-all reader per topic and
// name, as `ros2 topic echo` (or a rotorguard tool) would subscribe.
class Watcher {
 public:
  explicit Watcher(int domain) {
    participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant(domain, fdds::PARTICIPANT_QOS_DEFAULT);
    if (!participant_) throw std::runtime_error("no participant");
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  }
  ~Watcher() {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  // Subscribes `topic` with `type`; latched: transient-local.
  Capture& watch(const std::string& topic, fdds::TopicDataType* type, bool latched) {
    fdds::TypeSupport ts(type);
    if (ts.register_type(participant_) != ReturnCode_t::RETCODE_OK) throw std::runtime_error("register_type");
    fdds::Topic* t = participant_->create_topic(topic, ts.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (!t) throw std::runtime_error("create_topic " + topic);
    fdds::DataReaderQos qos;
    qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    qos.durability().kind = latched ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
    qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    qos.resource_limits().max_samples = 0, qos.resource_limits().max_instances = 0;
    qos.resource_limits().max_samples_per_instance = 0;
    captures_.push_back(std::make_unique<Capture>(ts.get()));
    if (!subscriber_->create_datareader(t, qos, captures_.back().get())) throw std::runtime_error("reader " + topic);
    return *captures_.back();
  }

 private:
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::vector<std::unique_ptr<Capture>> captures_;  // outlive the readers (deleted first)
};

struct Topics {
  Capture *imu, *state, *truth, *event, *flight;
};

// The plain names with rotorguard's types, and the ROS 2 names with the types
// built from ros2/rotorguard_msgs.
Topics watch_plain(Watcher& w) {
  return {&w.watch("rotorguard/imu", new ImuSamplePubSubType, false),
          &w.watch("rotorguard/state", new VehicleStatePubSubType, false),
          &w.watch("rotorguard/ground_truth", new GroundTruthPubSubType, false),
          &w.watch("rotorguard/vehicle_event", new VehicleEventPubSubType, true),
          &w.watch("rotorguard/record/flight", new FlightInfoPubSubType, true)};
}
Topics watch_ros2(Watcher& w) {
  return {&w.watch("rt/rotorguard/imu", new ros::ImuSample_PubSubType, false),
          &w.watch("rt/rotorguard/state", new ros::VehicleState_PubSubType, false),
          &w.watch("rt/rotorguard/ground_truth", new ros::GroundTruth_PubSubType, false),
          &w.watch("rt/rotorguard/vehicle_event", new ros::VehicleEvent_PubSubType, true),
          &w.watch("rt/rotorguard/record/flight", new ros::FlightInfo_PubSubType, true)};
}

constexpr double kSeconds = 3.0;
constexpr int kVehicles = 2;
constexpr std::size_t kImuSamples = kVehicles * 500 * 3;  // 500 Hz

struct Flight {
  ExitStatus plant, controller;
  std::string plant_log, controller_log;
};

// Controller and plant to the end of the flight. The plant starts once
// `readers` readers of each stream (under either name) matched, so that none
// misses a sample.
Flight fly(const TempDir& dir, int domain, const std::vector<std::string>& dds_args, const std::vector<std::string>& env,
           int readers) {
  const std::string d = std::to_string(domain), n = std::to_string(readers);
  const std::string p = dir.file("plant.yaml", plant_yaml(kSeconds, kVehicles, 21));
  const std::string c = dir.file("controller.yaml", controller_yaml("{type: hover, altitude_m: 3.0}"));
  std::vector<std::string> controller_argv = {bin("rotorguard-controller"), "--config", c, "--domain", d,
                                              "--log-level", "warn"};
  std::vector<std::string> plant_argv = {bin("rotorguard-plant"), "--config", p, "--domain", d, "--status-period",
                                         "0", "--plant-id", "1", "--wait-imu-readers", n, "--wait-state-readers", n,
                                         "--wait-truth-readers", n};
  controller_argv.insert(controller_argv.end(), dds_args.begin(), dds_args.end());
  plant_argv.insert(plant_argv.end(), dds_args.begin(), dds_args.end());
  Flight f;
  Child controller(controller_argv, dir.path("controller.log"), env);
  Child plant(plant_argv, dir.path("plant.log"), env);
  f.plant = plant.wait(std::chrono::seconds(120));
  controller.signal(SIGTERM);
  f.controller = controller.wait(std::chrono::seconds(10));
  f.plant_log = plant.log();
  f.controller_log = controller.log();
  return f;
}

// Waits until a capture holds `n` samples (reliable: they are on their way).
bool settle(const Capture& c, std::size_t n) {
  for (int i = 0; i < 500 && c.samples().size() < n; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return c.samples().size() >= n;
}

// Samples by vehicle_id: the first member of every type compared here, a
// little-endian uint32 after the 4-byte encapsulation header.
std::map<std::uint32_t, std::vector<Bytes>> by_vehicle(const std::vector<Bytes>& samples) {
  std::map<std::uint32_t, std::vector<Bytes>> m;
  for (const Bytes& b : samples) {
    if (b.size() < 8 || b[1] != 1) throw std::runtime_error("not a little-endian CDR sample");
    m[std::uint32_t(b[4]) | std::uint32_t(b[5]) << 8 | std::uint32_t(b[6]) << 16 | std::uint32_t(b[7]) << 24]
        .push_back(b);
  }
  return m;
}

std::vector<Bytes> imu_of_also_run;  // run A's plain IMU stream, for run B

TEST(Ros2Names, AlsoPublishesEveryTopicUnderItsRos2NameWithTheSameSamples) {
  constexpr int kDomain = 91;
  ShmCleanup cleanup(kDomain);
  TempDir dir;
  registerrotorguard_msgsTypes();
  // The ROS-side reader announces its type's TypeInformation; rotorguard's
  // twin writers announce none: Fast DDS then matches on the type name.
  ASSERT_NE(eprosima::fastrtps::types::TypeObjectFactory::get_instance()->get_type_information(
                "rotorguard_msgs::msg::dds_::ImuSample_"),
            nullptr);
  Watcher w(kDomain);
  const Topics plain = watch_plain(w), ros2 = watch_ros2(w);
  const Flight f = fly(dir, kDomain, {"--ros2-names", "also"}, {}, 2);
  ASSERT_TRUE(f.plant.exited && f.plant.code == 0) << f.plant_log;
  EXPECT_TRUE(f.controller.exited && f.controller.code == 0) << f.controller_log;

  struct Pair {
    const char* stream;
    Capture *plain, *ros2;
    std::size_t at_least;
  };
  for (const Pair& p : {Pair{"imu", plain.imu, ros2.imu, kImuSamples},
                        Pair{"state", plain.state, ros2.state, kVehicles * 250 * 3},  // 250 Hz control
                        Pair{"ground_truth", plain.truth, ros2.truth, kImuSamples},
                        Pair{"vehicle_event", plain.event, ros2.event, 2 * kVehicles},  // spawned ... finished
                        Pair{"record/flight", plain.flight, ros2.flight, kVehicles}}) {
    ASSERT_TRUE(settle(*p.plain, p.at_least)) << p.stream << ": " << p.plain->samples().size();
    ASSERT_TRUE(settle(*p.ros2, p.at_least)) << "rt/rotorguard/" << p.stream << ": " << p.ros2->samples().size();
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const auto a = p.plain->samples(), b = p.ros2->samples();
    ASSERT_EQ(a.size(), b.size()) << p.stream;
    // Each vehicle's samples in order (a keyed reader hands several
    // vehicles' samples out instance by instance, so not across vehicles).
    const auto a_by = by_vehicle(a), b_by = by_vehicle(b);
    ASSERT_EQ(a_by.size(), std::size_t(kVehicles)) << p.stream;
    for (const auto& [vehicle, samples] : a_by) {
      ASSERT_EQ(b_by.count(vehicle), 1u) << p.stream << ": vehicle " << vehicle;
      const auto& other = b_by.at(vehicle);
      ASSERT_EQ(samples.size(), other.size()) << p.stream << ": vehicle " << vehicle;
      for (std::size_t k = 0; k < samples.size(); ++k) {
        ASSERT_EQ(samples[k], other[k]) << p.stream << ": vehicle " << vehicle << "'s sample " << k
                                        << " differs between the two names";
      }
    }
    EXPECT_EQ(p.plain->keyed(), int(a.size())) << p.stream << ": rotorguard's own topic is keyed";
    EXPECT_EQ(p.ros2->keyed(), 0) << p.stream << ": the ROS 2 topic is keyless";
  }
  EXPECT_EQ(plain.imu->samples().size(), kImuSamples);
  imu_of_also_run = plain.imu->samples();
}

TEST(Ros2Names, OnlyHidesThePlainNamesAndTheFleetStillFlies) {
  constexpr int kDomain = 93;
  ShmCleanup cleanup(kDomain);
  TempDir dir;
  registerrotorguard_msgsTypes();
  Watcher w(kDomain);
  const Topics plain = watch_plain(w), ros2 = watch_ros2(w);
  // The whole fleet with only, from the environment: the controller reads
  // the plant's rt/rotorguard/control/state_batch, the plant the
  // controller's rt/rotorguard/control/command_batch.
  // A tool with only reads them too, one without sees nothing
  // (rotorguard-echo reads through dds::Participant, as every service does).
  const auto echo = [&](const std::string& names, const std::string& log) {
    return std::make_unique<Child>(std::vector<std::string>{bin("rotorguard-echo"), "vehicle_event", "--seconds",
                                                            "20", "--domain", std::to_string(kDomain),
                                                            "--ros2-names", names},
                                   dir.path(log));
  };
  auto echo_only = echo("only", "echo-only.log"), echo_off = echo("off", "echo-off.log");
  const Flight f = fly(dir, kDomain, {}, {"ROTORGUARD_ROS2_NAMES=only"}, 1);
  ASSERT_TRUE(f.plant.exited && f.plant.code == 0) << f.plant_log;
  EXPECT_TRUE(f.controller.exited && f.controller.code == 0) << f.controller_log;
  ASSERT_TRUE(settle(*ros2.imu, kImuSamples)) << ros2.imu->samples().size();
  ASSERT_TRUE(settle(*ros2.event, 2 * kVehicles));
  ASSERT_TRUE(settle(*ros2.flight, kVehicles));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(ros2.imu->samples().size(), kImuSamples);
  for (const Capture* c : {plain.imu, plain.state, plain.truth, plain.event, plain.flight}) {
    EXPECT_EQ(c->ever_matched(), 0) << "a plain-named reader matched a writer";
    EXPECT_TRUE(c->samples().empty());
  }
  // The same flight as with also (same configuration and seed, lockstep).
  if (!imu_of_also_run.empty()) {
    EXPECT_TRUE(by_vehicle(ros2.imu->samples()) == by_vehicle(imu_of_also_run))
        << "the IMU stream with only differs from the one with also";
  }
  EXPECT_EQ(echo_only->wait(std::chrono::seconds(40)).code, 0) << echo_only->log();
  EXPECT_EQ(echo_off->wait(std::chrono::seconds(40)).code, 0) << echo_off->log();
  const auto samples_in = [](const std::string& log) {
    int n = 0;
    for (std::size_t at = 0; (at = log.find("\"vehicle_id\"", at)) != std::string::npos; ++at) ++n;
    return n;
  };
  EXPECT_EQ(samples_in(echo_only->log()), int(ros2.event->samples().size())) << echo_only->log();
  EXPECT_EQ(samples_in(echo_off->log()), 0) << echo_off->log();
}

// The fault status (rotorguard-inference's, written through
// dds::Participant::writer as every stream is) gets its twin with also: a
// reader of the type built from the committed FaultStatus.msg, joining late,
// gets the keyed topic's samples byte for byte (fixed arrays of an enum and of
// floats, an octet, a boolean).
TEST(Ros2Names, AlsoGivesTheFaultStatusItsTwinWithTheSameBytes) {
  constexpr int kDomain = 94;
  ShmCleanup cleanup(kDomain);
  registerrotorguard_msgsTypes();
  dds::ParticipantOptions o;
  o.domain_id = kDomain;
  o.name = "ros2-names-test-fault-status";
  o.ros2_names = "also";
  dds::Participant p(o);
  dds::Writer<FaultStatus> w = p.writer<FaultStatus>(dds::stream::kFaultStatus, dds::profile::kLatchedWriter);
  ASSERT_NE(w.raw_twin(), nullptr);
  EXPECT_EQ(w.raw()->get_topic()->get_name(), "rotorguard/fault_status");
  EXPECT_EQ(w.raw_twin()->get_topic()->get_name(), "rt/rotorguard/fault_status");
  EXPECT_EQ(w.raw_twin()->get_topic()->get_type_name(), "rotorguard_msgs::msg::dds_::FaultStatus_");
  for (std::uint32_t vehicle : {1u, 2u}) {
    FaultStatus s;
    s.vehicle_id(vehicle), s.timestamp(1000 + vehicle), s.stamp_ns(7'000'000'000 + vehicle), s.seq(3500 + vehicle);
    s.motor_failure_mask(std::uint16_t(1u << vehicle));
    s.rotor_condition({CONDITION_HOVER, CONDITION_FAILURE, CONDITION_ABRUPT, CONDITION_HOVER});
    s.rotor_confidence({0.125f, 0.75f, 0.0625f, 0.0625f});
    s.state(DETECTION_ALARM), s.alarm_condition(CONDITION_FAILURE), s.alarm_rotor(std::uint8_t(vehicle + 1));
    s.changed(vehicle == 1);
    ASSERT_TRUE(w.write(s));
  }
  Watcher watcher(kDomain);
  Capture& plain = watcher.watch("rotorguard/fault_status", new FaultStatusPubSubType, true);
  Capture& ros2 = watcher.watch("rt/rotorguard/fault_status", new ros::FaultStatus_PubSubType, true);
  ASSERT_TRUE(settle(plain, 2)) << plain.samples().size();
  ASSERT_TRUE(settle(ros2, 2)) << ros2.samples().size();
  EXPECT_EQ(by_vehicle(plain.samples()), by_vehicle(ros2.samples()));
  EXPECT_EQ(plain.keyed(), 2);
  EXPECT_EQ(ros2.keyed(), 0) << "the ROS 2 topic is keyless";
}

}  // namespace
}  // namespace rotorguard::testing

// In one process through dds::Participant, as every service reads and
// writes: a writer with also reaches readers of both names (a MatchCounter
// sums them), readers with only read the ROS names (a share of the vehicles
// too: the vehicle filter under the ROS type names), and a writer with only
// is not seen under the plain name.
namespace rotorguard::dds {
namespace {

constexpr int kDomain = 92;

ParticipantOptions options(const char* names) {
  ParticipantOptions o;
  o.domain_id = kDomain;
  o.name = std::string("ros2-names-test-") + names;
  o.ros2_names = names;
  return o;
}

struct Seen {
  std::mutex mu;
  std::vector<std::uint64_t> seqs;
  std::vector<std::uint32_t> vehicles;
  int with_instance = 0;
  std::size_t size() {
    std::lock_guard<std::mutex> l(mu);
    return seqs.size();
  }
};

auto collect(Seen& seen) {
  return [&seen](const ImuSample& s, const fdds::SampleInfo& info) {
    std::lock_guard<std::mutex> l(seen.mu);
    seen.seqs.push_back(s.seq());
    seen.vehicles.push_back(s.vehicle_id());
    if (info.instance_handle.isDefined()) ++seen.with_instance;
  };
}

TEST(Ros2NamesInProcess, AlsoReachesBothNamesAndOnlyReadsTheRosNames) {
  Seen plain, ros, ros_share;
  // Readers first (declared before their participants: they outlive them).
  std::unique_ptr<Reader<ImuSample>> plain_reader, ros_reader, share_reader;
  Participant off(options("off")), only(options("only")), also(options("also"));
  EXPECT_EQ(also.ros2_names(), Ros2Names::kAlso);
  plain_reader = off.reader<ImuSample>(stream::kImu, profile::kStreamReaderReliable, collect(plain));
  ros_reader = only.reader<ImuSample>(stream::kImu, profile::kStreamReaderReliable, collect(ros));
  share_reader = only.reader<ImuSample>(stream::kImu, profile::kStreamReaderReliable, collect(ros_share),
                                        VehicleSet::parse("2", "test"));
  MatchCounter counter;
  Writer<ImuSample> w = also.writer<ImuSample>(stream::kImu, profile::kStreamWriter, &counter);
  ASSERT_NE(w.raw_twin(), nullptr);
  EXPECT_EQ(w.raw()->get_topic()->get_name(), "rotorguard/imu");
  EXPECT_EQ(w.raw_twin()->get_topic()->get_name(), "rt/rotorguard/imu");
  EXPECT_EQ(w.raw_twin()->get_topic()->get_type_name(), "rotorguard_msgs::msg::dds_::ImuSample_");
  ASSERT_TRUE(wait_until([&] { return w.matched() == 3 && plain_reader->matched() == 1 && ros_reader->matched() == 1 &&
                                      share_reader->matched() == 1; },
                         std::chrono::seconds(10)))
      << "matched " << w.matched();
  EXPECT_EQ(counter.readers(), 3) << "a MatchCounter hears both writers";
  for (std::uint64_t k = 0; k < 100; ++k) {
    ImuSample s;
    s.vehicle_id(1 + k % 2), s.seq(k), s.stamp_ns(k * 2'000'000);
    ASSERT_TRUE(w.write(s));
  }
  ASSERT_TRUE(wait_until([&] { return plain.size() == 100 && ros.size() == 100 && ros_share.size() == 50; },
                         std::chrono::seconds(10)))
      << plain.size() << " " << ros.size() << " " << ros_share.size();
  // Each vehicle's in order (a keyed reader hands vehicles out instance by instance).
  const auto per_vehicle = [](const Seen& x) {
    std::map<std::uint32_t, std::vector<std::uint64_t>> m;
    for (std::size_t k = 0; k < x.seqs.size(); ++k) m[x.vehicles[k]].push_back(x.seqs[k]);
    return m;
  };
  EXPECT_EQ(per_vehicle(plain), per_vehicle(ros));
  EXPECT_EQ(per_vehicle(ros).size(), 2u);
  for (std::uint32_t v : ros_share.vehicles) EXPECT_EQ(v, 2u);
  EXPECT_EQ(plain.with_instance, 100) << "rotorguard's own topic is keyed";
  EXPECT_EQ(ros.with_instance, 0) << "the ROS-named topic is keyless";
  EXPECT_EQ(w.wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0)), ReturnCode_t::RETCODE_OK);

  // A writer with only: readers of the ROS name, none of the own name.
  Writer<ImuSample> w_only = only.writer<ImuSample>(stream::kImu, profile::kStreamWriter);
  EXPECT_EQ(w_only.raw_twin(), nullptr);
  EXPECT_EQ(w_only.raw()->get_topic()->get_name(), "rt/rotorguard/imu");
  ASSERT_TRUE(wait_until([&] { return w_only.matched() == 2; }, std::chrono::seconds(10))) << w_only.matched();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(w_only.matched(), 2) << "only the two ROS-named readers";
  EXPECT_EQ(plain_reader->matched(), 1) << "the own name's reader sees the also writer alone";
}

// Two fleets in one process: each participant keeps its own prefix (there
// is no process-wide one), so a fleet's writer reaches its fleet's reader
// alone, under the ROS name too.
TEST(TopicPrefixInProcess, TwoParticipantsOfTwoPrefixesDoNotSeeEachOther) {
  Seen a_seen, b_seen;
  std::unique_ptr<Reader<ImuSample>> a_reader, b_reader;
  ParticipantOptions a_options = options("also"), b_options = options("also");
  a_options.topic_prefix = "fleet_a/";
  b_options.topic_prefix = "fleet_b/";
  Participant a(a_options), b(b_options);
  EXPECT_EQ(a.topic_name(stream::kImu), "fleet_a/imu");
  EXPECT_EQ(b.topic_prefix(), "fleet_b/");
  a_reader = a.reader<ImuSample>(stream::kImu, profile::kStreamReaderReliable, collect(a_seen));
  b_reader = b.reader<ImuSample>(stream::kImu, profile::kStreamReaderReliable, collect(b_seen));
  Writer<ImuSample> w = b.writer<ImuSample>(stream::kImu, profile::kStreamWriter);
  EXPECT_EQ(w.raw()->get_topic()->get_name(), "fleet_b/imu");
  EXPECT_EQ(w.raw_twin()->get_topic()->get_name(), "rt/fleet_b/imu");
  ASSERT_TRUE(wait_until([&] { return w.matched() == 1 && b_reader->matched() == 1; }, std::chrono::seconds(10)))
      << "matched " << w.matched();
  for (std::uint64_t k = 0; k < 20; ++k) {
    ImuSample s;
    s.vehicle_id(1), s.seq(k), s.stamp_ns(k * 2'000'000);
    ASSERT_TRUE(w.write(s));
  }
  ASSERT_TRUE(wait_until([&] { return b_seen.size() == 20; }, std::chrono::seconds(10))) << b_seen.size();
  EXPECT_EQ(w.wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0)), ReturnCode_t::RETCODE_OK);
  EXPECT_EQ(a_reader->matched(), 0) << "fleet_a's reader matched fleet_b's writer";
  EXPECT_EQ(a_seen.size(), 0u);
}

}  // namespace
}  // namespace rotorguard::dds
