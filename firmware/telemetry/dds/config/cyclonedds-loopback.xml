<?xml version="1.0" encoding="UTF-8"?>
<!-- Parallax default Cyclone DDS configuration: this machine only (tests, the demo, the
     simulator). Loopback interface, no multicast (there is none on lo, and none is wanted);
     peers are found by unicast SPDP to 127.0.0.1 at the ports of participant indices
     0..MaxAutoParticipantIndex, which is why each participant takes an index (auto).
     Measured to work with Cyclone DDS 0.10.2 here (docs/design-defaults.md, "Platform facts").
     Use:  CYCLONEDDS_URI=file://$PWD/firmware/telemetry/dds/config/cyclonedds-loopback.xml
     or DdsConfig::cyclonedds_config (the firmware and parallax-monitor pass it via the API).
     A ROS 2 node on the same machine talks to the robot if it uses the same file
     (RMW_IMPLEMENTATION=rmw_cyclonedds_cpp CYCLONEDDS_URI=...) and ROS_DOMAIN_ID. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <!-- room for the firmware, a monitor, a few ROS 2 nodes and tests running together -->
      <MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
