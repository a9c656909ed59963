<?xml version="1.0" encoding="UTF-8"?>
<!-- rotorguard's participant as a CLIENT of a Fast DDS Discovery Server, for
     large deployments: each participant announces itself to the server
     alone, which tells it about the endpoints it matches, instead of every
     participant to every other; samples still go straight between the
     services (UDPv4 unicast). Start the server on one host (fastdds-tools):
       fastdds discovery -i 0 -l 10.77.0.1 -p 11811
     and select this file on every host with
       FASTRTPS_DEFAULT_PROFILES_FILE=config/dds/discovery-server.xml
     replacing the server's address and port below with yours. The prefix is
     the one `fastdds discovery -i 0` takes (server id 0). The address as
     shipped is the private one of tests/integration/multi_host_test.cpp.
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
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>10.77.0.1</address><port>11811</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
          </discovery_config>
        </builtin>
        <userTransports>
          <transport_id>rotorguard_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
