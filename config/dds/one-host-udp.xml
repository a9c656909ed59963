<?xml version="1.0" encoding="UTF-8"?>
<!-- rotorguard's participant on ONE host without shared memory: UDPv4 only
     (multicast discovery, loopback for the host's own traffic). For hosts
     whose services may be killed and restarted (systemd Restart=, a crashed
     process): with Fast DDS 2.9's shared-memory transport a process started
     again after a SIGKILL can reuse the dead one's port while its peers keep
     writing into the old segment, and then it matches every writer but
     receives nothing (eProsima/Fast-DDS#5053, #2811; seen here in about one
     restart in three). UDP costs more per sample (README, "Live inference")
     and recovers every time. Select it as any profile:
       FASTRTPS_DEFAULT_PROFILES_FILE=config/dds/one-host-udp.xml -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>rotorguard_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="rotorguard_participant">
      <rtps>
        <name>rotorguard</name>
        <userTransports>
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
