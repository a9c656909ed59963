<?xml version="1.0" encoding="UTF-8"?>
<!-- rotorguard's participant across SEVERAL HOSTS without multicast: UDPv4
     only, discovery by unicast to the hosts listed as initial peers (every
     participant announces itself to each of them, its own host included).
     Select it on every host with
       FASTRTPS_DEFAULT_PROFILES_FILE=config/dds/multi-host.xml
     (a launch file's dds.profiles, or a service's dds-profiles option), and
     replace the addresses below with your hosts'. Fast DDS tries participant
     ids 0-3 on each peer: up to four rotorguard processes per host are found;
     list a host twice with explicit ports, or use discovery-server.xml, for
     more. The addresses as shipped are the private ones of
     tests/integration/multi_host_test.cpp's network namespaces.
     The QoS of readers and writers stay those of rotorguard.xml. -->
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
        <builtin>
          <initialPeersList>
            <locator><udpv4><address>10.77.0.1</address></udpv4></locator>
            <locator><udpv4><address>10.77.0.2</address></udpv4></locator>
            <locator><udpv4><address>10.77.0.3</address></udpv4></locator>
            <locator><udpv4><address>10.77.0.4</address></udpv4></locator>
          </initialPeersList>
        </builtin>
        <userTransports>
          <transport_id>rotorguard_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
