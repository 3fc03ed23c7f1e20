<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS without shared memory: UDPv4 only. For containers and network namespaces, and whenever processes
     on one host must be observable on the network (tcpdump, Wireshark).
     Use: export FASTRTPS_DEFAULT_PROFILES_FILE=$PWD/deploy/fastdds/udp-only.xml -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>udp</transport_id>
        <type>UDPv4</type>
        <maxMessageSize>65500</maxMessageSize>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="tactile_udp_only" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
