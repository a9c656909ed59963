<?xml version="1.0" encoding="UTF-8"?>
<!-- rotorguard's participant on ONE host (the default, when neither
     FASTRTPS_DEFAULT_PROFILES_FILE nor dds-profiles names another file): the
     same two transports as Fast DDS's defaults, shared memory between the
     host's processes and UDPv4 (multicast discovery) for everything else, so
     any DDS tool on the network can watch the topics. The QoS of readers and
     writers are in rotorguard.xml. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!-- The same two transports as Fast DDS's defaults (shared memory for this
         host, UDPv4 for everything else), with a deeper shared-memory queue: the
         default 512 KB segment and 512-message port overflowed when a lockstep
         plant published a burst for 16 vehicles, and every overflow cost a
         reliable repair. Its pages stay in /dev/shm once touched: 4 MB (8 MB
         before) keeps two lockstep runs of seven services in a container's
         64 MB. -->
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>rotorguard_shm</transport_id>
        <type>SHM</type>
        <segment_size>4194304</segment_size>
        <port_queue_capacity>8192</port_queue_capacity>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>rotorguard_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="rotorguard_participant">
      <rtps>
        <name>rotorguard</name>
        <userTransports>
          <transport_id>rotorguard_shm</transport_id>
          <transport_id>rotorguard_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

  </profiles>
</dds>
