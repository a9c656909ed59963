// ROS 2 names (ros2_names.hpp): the name mappings, the keyless twin's QoS
// and bytes. Over Fast DDS: tests/integration/ros2_names_test.cpp.
#include <gtest/gtest.h>

#include <cstdlib>
#include <vector>

#include "dds/ros2_names.hpp"
#include "dds/types.hpp"

namespace rotorguard::dds {
namespace {

TEST(Ros2Names, ModesFromTheOptionOrTheEnvironment) {
  EXPECT_EQ(parse_ros2_names("also", "--ros2-names"), Ros2Names::kAlso);
  EXPECT_EQ(parse_ros2_names("only", "--ros2-names"), Ros2Names::kOnly);
  EXPECT_EQ(parse_ros2_names("off", "--ros2-names"), Ros2Names::kOff);
  try {
    parse_ros2_names("both", "--ros2-names");
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "--ros2-names: 'both' is not off, also or only");
  }
  unsetenv(kRos2NamesVariable);
  EXPECT_EQ(resolve_ros2_names(""), Ros2Names::kOff);
  setenv(kRos2NamesVariable, "only", 1);
  EXPECT_EQ(resolve_ros2_names(""), Ros2Names::kOnly);
  EXPECT_EQ(resolve_ros2_names("also"), Ros2Names::kAlso);  // the option wins
  setenv(kRos2NamesVariable, "yes", 1);
  EXPECT_THROW(resolve_ros2_names(""), std::invalid_argument);
  unsetenv(kRos2NamesVariable);
}

TEST(Ros2Names, TypeAndTopicNamesAsRos2MapsThem) {
  EXPECT_EQ(ros2_type_name("rotorguard::Detection"), "rotorguard_msgs::msg::dds_::Detection_");
  EXPECT_EQ(rotorguard_type_name("rotorguard_msgs::msg::dds_::Detection_"), "rotorguard::Detection");
  EXPECT_EQ(ros2_type_name("px4_msgs::msg::dds_::SensorCombined_"), "px4_msgs::msg::dds_::SensorCombined_");
  EXPECT_EQ(rotorguard_type_name("px4_msgs::msg::dds_::SensorCombined_"), "");
  EXPECT_THROW(ros2_type_name("other::Thing"), std::invalid_argument);
  EXPECT_THROW(ros2_type_name("rotorguard::inner::Thing"), std::invalid_argument);

  EXPECT_EQ(ros2_dds_topic("rotorguard/detection"), "rt/rotorguard/detection");
  EXPECT_EQ(ros2_topic_error("rotorguard/imu/batch"), "");
  EXPECT_EQ(ros2_topic_error("rotorguard/control/state_batch"), "");
  EXPECT_NE(ros2_topic_error("fleet-a/imu"), "");
  EXPECT_NE(ros2_topic_error("fleet.a/imu"), "");
  EXPECT_NE(ros2_topic_error("a//imu"), "");
  EXPECT_NE(ros2_topic_error("a/imu/"), "");
  EXPECT_NE(ros2_topic_error("a/3d"), "");
}

TEST(Ros2Names, APrefixRos2CannotHaveIsRefusedAtStartUp) {
  ParticipantOptions o;
  o.ros2_names = "also";
  resolve_domain(o);
  EXPECT_EQ(o.ros2_names, "also");
  EXPECT_EQ(o.topic_prefix, default_topic_prefix());
  o.ros2_names = "";
  setenv(kRos2NamesVariable, "only", 1);
  resolve_domain(o);
  EXPECT_EQ(o.ros2_names, "only");
  unsetenv(kRos2NamesVariable);
  ParticipantOptions bad;
  bad.topic_prefix = "fleet-a/";
  bad.ros2_names = "also";
  EXPECT_THROW(resolve_domain(bad), std::invalid_argument);
  bad.ros2_names = "off";
  EXPECT_NO_THROW(resolve_domain(bad));  // plain DDS names may have '-'
  EXPECT_EQ(bad.topic_prefix, "fleet-a/");
}

TEST(TopicPrefix, EachParticipantKeepsItsOwnAndNoneIsProcessWide) {
  // Two fleets' prefixes in one process: neither changes the other's topics.
  EXPECT_EQ(resolve_topic_prefix(""), default_topic_prefix());
  EXPECT_EQ(resolve_topic_prefix("fleet-a/"), "fleet-a/");
  EXPECT_EQ(topic_name("fleet-b/", stream::kImu), "fleet-b/imu");
  try {
    resolve_topic_prefix("no spaces", "--topic-prefix");
    ADD_FAILURE() << "a prefix with a space was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--topic-prefix: 'no spaces' is not a topic prefix"), std::string::npos)
        << e.what();
  }
  setenv(kTopicPrefixVariable, "from-env/", 1);
  EXPECT_EQ(default_topic_prefix(), "from-env/");
  EXPECT_EQ(resolve_topic_prefix("given/"), "given/");
  setenv(kTopicPrefixVariable, "bad prefix", 1);
  EXPECT_THROW(default_topic_prefix(), std::invalid_argument);
  unsetenv(kTopicPrefixVariable);
  EXPECT_EQ(default_topic_prefix(), kDefaultTopicPrefix);
}

TEST(Ros2Names, KeylessTwinKeepsWhatTheKeyedTopicKeptPerVehicle) {
  namespace f = eprosima::fastdds::dds;
  f::HistoryQosPolicy h;
  f::ResourceLimitsQosPolicy r;
  h.kind = f::KEEP_LAST_HISTORY_QOS, h.depth = 16;
  r.max_samples = 0, r.max_instances = 0, r.max_samples_per_instance = 16;
  widen_for_keyless(h, r);
  EXPECT_EQ(h.depth, 16 * kKeylessInstances);
  EXPECT_EQ(r.max_samples_per_instance, h.depth);
  EXPECT_EQ(r.max_samples, 0);
  // stream_writer: keep-all, 1000 per vehicle, 256 vehicles.
  h.kind = f::KEEP_ALL_HISTORY_QOS, h.depth = 1;
  r.max_samples = 256000, r.max_instances = 256, r.max_samples_per_instance = 1000;
  widen_for_keyless(h, r);
  EXPECT_EQ(r.max_samples_per_instance, 256000);
}

TEST(Ros2Names, TheTwinsBytesAreTheKeyedTypes) {
  ImuSample s;
  s.vehicle_id(7), s.stamp_ns(123456789), s.seq(42), s.gyro({0.1, -0.2, 0.3}), s.specific_force({1, 2, -9.81});
  ImuSamplePubSubType own;
  Ros2TwinType<ImuSamplePubSubType> twin;
  EXPECT_STREQ(twin.getName(), "rotorguard_msgs::msg::dds_::ImuSample_");
  EXPECT_FALSE(twin.m_isGetKeyDefined);
  EXPECT_TRUE(own.m_isGetKeyDefined);
  EXPECT_FALSE(twin.auto_fill_type_information());
  EXPECT_FALSE(twin.auto_fill_type_object());
  eprosima::fastrtps::rtps::SerializedPayload_t a(own.m_typeSize), b(twin.m_typeSize);
  ASSERT_TRUE(own.serialize(&s, &a));
  ASSERT_TRUE(twin.serialize(&s, &b));
  ASSERT_EQ(a.length, b.length);
  EXPECT_EQ(std::vector<unsigned char>(a.data, a.data + a.length), std::vector<unsigned char>(b.data, b.data + b.length));
}

}  // namespace
}  // namespace rotorguard::dds
