<?xml version="1.0" encoding="UTF-8" ?>
<!-- Cyclone DDS across lab machines without multicast: unicast discovery to known hosts. Copy, replace the
     interface name and the example addresses, give every machine the same peer list.
     Use: export CYCLONEDDS_URI=file:///path/to/your-copy.xml -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="eth0"/>  <!-- REPLACE with the interface facing the other machines -->
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>50</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="192.0.2.11"/>  <!-- REPLACE these documentation addresses (RFC 5737) -->
        <Peer address="192.0.2.12"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
