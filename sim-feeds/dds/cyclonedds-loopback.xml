<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS on this machine only (README "Running the daemon", the
     HIL commands): the loopback interface, no multicast (lo has none),
     discovery by unicast to 127.0.0.1 with participant indices so that
     several processes (daemon, feed, watch) find each other.
     Use: export CYCLONEDDS_URI=file://$PWD/sim-feeds/dds/cyclonedds-loopback.xml -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>
    </Discovery>
  </Domain>
</CycloneDDS>
