<?xml version="1.0" encoding="UTF-8"?>
<!-- rotorguard's Fast DDS 2.x QoS profiles (one host: the default SHM + UDP
     transports, UDP kept so any DDS tool on the network can watch the topics).
     Services pick these by name; a user file in FASTRTPS_DEFAULT_PROFILES_FILE
     can override or add profiles.
     Resource limits: Fast DDS allows 10 instances (vehicles) per reader/writer by
     default; rotorguard lifts that (0 = unlimited) and bounds memory by the
     keep-last depth per vehicle instead. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="rotorguard_participant">
      <rtps>
        <name>rotorguard</name>
      </rtps>
    </participant>

    <!-- High-rate streams (IMU, state): reliable writer so that reliable readers
         (recorder, lockstep) lose nothing, best-effort readers may still match;
         keep-last per vehicle so the writer never blocks the plant. -->
    <data_writer profile_name="stream_writer">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1000</depth></historyQos>
        <resourceLimitsQos><max_samples>0</max_samples><max_instances>0</max_instances><max_samples_per_instance>1000</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="stream_reader_reliable">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1000</depth></historyQos>
        <resourceLimitsQos><max_samples>0</max_samples><max_instances>0</max_instances><max_samples_per_instance>1000</max_samples_per_instance></resourceLimitsQos>
      </topic>
    </data_reader>
    <data_reader profile_name="stream_reader_best_effort">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>100</depth></historyQos>
        <resourceLimitsQos><max_samples>0</max_samples><max_instances>0</max_instances><max_samples_per_instance>100</max_samples_per_instance></resourceLimitsQos>
      </topic>
    </data_reader>

    <!-- Commands (motor commands): reliable. -->
    <data_writer profile_name="command_writer">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>100</depth></historyQos>
        <resourceLimitsQos><max_samples>0</max_samples><max_instances>0</max_instances><max_samples_per_instance>100</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="command_reader">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>100</depth></historyQos>
        <resourceLimitsQos><max_samples>0</max_samples><max_instances>0</max_instances><max_samples_per_instance>100</max_samples_per_instance></resourceLimitsQos>
      </topic>
    </data_reader>

    <!-- Low-rate facts a late joiner must still see (missions, events). -->
    <data_writer profile_name="latched_writer">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
        <resourceLimitsQos><max_samples>0</max_samples><max_instances>0</max_instances><max_samples_per_instance>16</max_samples_per_instance></resourceLimitsQos>
      </topic>
    </data_writer>
    <data_reader profile_name="latched_reader">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
        <resourceLimitsQos><max_samples>0</max_samples><max_instances>0</max_instances><max_samples_per_instance>16</max_samples_per_instance></resourceLimitsQos>
      </topic>
    </data_reader>
  </profiles>
</dds>
