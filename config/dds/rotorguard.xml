<?xml version="1.0" encoding="UTF-8"?>
<!-- rotorguard's Fast DDS 2.x QoS profiles for its readers and writers, which
     services pick by name. Every service loads this file; the participant's
     profile (transports and discovery) comes from another one:
       one-host.xml          the default: shared memory + UDP on one host
       multi-host.xml        several hosts, UDP unicast to listed peers
       discovery-server.xml  clients of a Fast DDS Discovery Server
     chosen as Fast DDS 2.x chooses profiles, by
     FASTRTPS_DEFAULT_PROFILES_FILE=config/dds/multi-host.xml (or a service's
     dds-profiles option); a file of your own may define the participant
     profile "rotorguard_participant" and any profiles of other names.
     Resource limits: Fast DDS allows 10 instances (vehicles) per reader/writer by
     default; rotorguard lifts that (0 = unlimited) and bounds memory by the
     keep-last depth per vehicle instead. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!-- High-rate streams (IMU, state), lockstep: reliable and keep-all, so that
         every reliable reader (controller, recorder) gets every sample and a slow
         one holds the plant back (write() blocks while the history is full)
         instead of losing data. Keep-all also keeps the history free of holes:
         Fast DDS 2.9 computes GAPs for every hole at every heartbeat, which with a
         deep keep-last history over many vehicles ate the writer's time.
         Best-effort readers still match. Limits: 256 vehicles per writer, 1000
         unacknowledged samples per vehicle (~1 s of IMU) before write() waits. -->
    <data_writer profile_name="stream_writer">
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>30</sec><nanosec>0</nanosec></max_blocking_time>
        </reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos><max_samples>256000</max_samples><max_instances>256</max_instances><max_samples_per_instance>1000</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <!-- rotorguard-inference's detections: reliable and never blocking (the
         inference thread must not wait for a reader), with a history of 1000
         per vehicle (2 s at 500 Hz) so that a recorder that falls behind for a
         moment loses nothing. -->
    <data_writer profile_name="detection_writer">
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
        <heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <!-- High-rate streams, realtime: the plant never waits for a reader; a reader
         that falls more than a few samples behind loses the oldest. -->
    <data_writer profile_name="stream_writer_realtime">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos>
        <resourceLimitsQos><max_samples>0</max_samples><max_instances>0</max_instances><max_samples_per_instance>8</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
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

    <!-- Commands (motor commands): reliable and transient-local. Discovery is
         asymmetric: the plant's reader may match the controller's writer before
         the writer matches the reader, and a volatile writer would drop the
         commands written in between (the lockstep's first step then never comes).
         Transient-local hands the last commands per vehicle to a late match. -->
    <data_writer profile_name="command_writer">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
        <resourceLimitsQos><max_samples>0</max_samples><max_instances>0</max_instances><max_samples_per_instance>4</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="command_reader">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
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
