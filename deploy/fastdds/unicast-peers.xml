<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS across lab machines when the network does not carry multicast (some Wi-Fi, VPNs, cloud): discovery
     by unicast to a list of known hosts. Copy this file, replace the example addresses with your machines', and
     give every machine the same list (Cyclone: deploy/cyclonedds/unicast-peers.xml).
     Use: export FASTRTPS_DEFAULT_PROFILES_FILE=/path/to/your-copy.xml -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="tactile_unicast_peers" is_default_profile="true">
      <rtps>
        <builtin>
          <initialPeersList>
            <!-- one locator per machine; REPLACE these documentation addresses (RFC 5737) -->
            <locator><udpv4><address>192.0.2.11</address></udpv4></locator>
            <locator><udpv4><address>192.0.2.12</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
