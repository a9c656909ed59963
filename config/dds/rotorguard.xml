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
     keep-last depth per vehicle instead.
     Data sharing is off for the keep-all stream writers: Fast DDS would
     give each (of a bounded type) a pool in /dev/shm sized by its history,
     83 MB for 256,000 samples, and fill it round as the run goes on; a full
     tmpfs (a container's is 64 MB) then kills the process with SIGBUS. Their
     samples go through the shared-memory transport (one-host.xml), whose
     segments are bounded (a 32-vehicle lockstep run of seven services
     held 33 MB of /dev/shm, and no pool of another profile). -->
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
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>30</sec><nanosec>0</nanosec></max_blocking_time>
        </reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration>
        </liveliness>
        <deadline><period><sec>0</sec><nanosec>500000000</nanosec></period></deadline>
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
         inference thread must not wait for a reader), with a history of 4000
         per vehicle (8 s at 500 Hz; 0.9 s of a lockstep run at 9x real time)
         so that a recorder that falls behind for a moment loses nothing: with
         1000, a recorder across the multi-host test's network namespaces
         sometimes lost up to 222 of a 2000-sample flight's detections.
         Volatile: transient-local would hand a late reader (a lockstep
         campaign's second wave of controllers) every vehicle's 4000 before
         the one it waits for, which took minutes. -->
    <data_writer profile_name="detection_writer">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration>
        </liveliness>
        <deadline><period><sec>0</sec><nanosec>500000000</nanosec></period></deadline>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4000</depth></historyQos>
        <resourceLimitsQos><max_samples>0</max_samples><max_instances>0</max_instances><max_samples_per_instance>4000</max_samples_per_instance></resourceLimitsQos>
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
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration>
        </liveliness>
        <deadline><period><sec>0</sec><nanosec>500000000</nanosec></period></deadline>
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
    <!-- A lockstep controller's detections (fault_reaction.wait_for_detection):
         it waits for each step's one, so none may be lost (its plant starts
         only once this reader has matched the detector's writer). -->
    <data_reader profile_name="detection_reader_lockstep">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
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

    <!-- Low-rate facts a late joiner must still see (missions, events). A
         sample lost on the way (a reader's full shared-memory port) is sent
         again at the next heartbeat: every 100 ms rather than Fast DDS's 3 s,
         so that the last events of a run reach every reader while the plant
         waits for their acknowledgements before it exits. -->
    <data_writer profile_name="latched_writer">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
        <resourceLimitsQos><max_samples>0</max_samples><max_instances>0</max_instances><max_samples_per_instance>16</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <!-- rotorguard-replay --as px4: PX4's sensor_combined as its uXRCE-DDS
         agent writes it, best effort and volatile. -->
    <data_writer profile_name="replay_px4_writer">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>5</depth></historyQos></topic>
    </data_writer>
    <!-- rotorguard-inference's health (about 1 Hz): latched, and asserting
         its writer's liveliness with every sample, so that a reader that asks
         (monitor_latched_reader) learns within 3 s that the process died or
         stopped. -->
    <data_writer profile_name="health_writer">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>3</sec><nanosec>0</nanosec></lease_duration>
        </liveliness>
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

    <!-- rotorguard-monitor's readers: they request what the writers above
         offer, so that a dead or stalled peer becomes an event within a
         bounded time. Liveliness is MANUAL_BY_TOPIC: each writer asserts its
         own by writing (the streams at 250-500 Hz per vehicle, the health
         about once a second), and a reader learns that a writer is not alive
         when nothing came from it for the lease: 1 s for streams, 3 s for the
         health (a process killed or stopped, or one that stopped publishing).
         Not AUTOMATIC: with Fast DDS 2.9 one live participant's automatic
         assertions keep every other participant's automatic writers alive on
         the reader's side (eProsima/Fast-DDS#4373, fixed in 2.10+), so a dead
         process was never reported. Deadline: a vehicle with no new sample
         for 0.5 s on a stream. A reader may only request a lease and a
         deadline at least as long as the writer offers; readers that request
         none (the services') match too. -->
    <data_reader profile_name="monitor_stream_reader">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration>
        </liveliness>
        <deadline><period><sec>0</sec><nanosec>500000000</nanosec></period></deadline>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>100</depth></historyQos>
        <resourceLimitsQos><max_samples>0</max_samples><max_instances>0</max_instances><max_samples_per_instance>100</max_samples_per_instance></resourceLimitsQos>
      </topic>
    </data_reader>
    <data_reader profile_name="monitor_latched_reader">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>3</sec><nanosec>0</nanosec></lease_duration>
        </liveliness>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
        <resourceLimitsQos><max_samples>0</max_samples><max_instances>0</max_instances><max_samples_per_instance>16</max_samples_per_instance></resourceLimitsQos>
      </topic>
    </data_reader>
  </profiles>
</dds>
