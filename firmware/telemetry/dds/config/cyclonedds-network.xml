<?xml version="1.0" encoding="UTF-8"?>
<!-- Parallax Cyclone DDS configuration for a real network (robot + operator laptop, or the
     robot and ROS 2 machines on one LAN). Not used by any test. Copy it, then set:
       NetworkInterface  the robot's interface to the LAN (name="eth0" / "wlan0", or
                         address="<its IPv4 address>"); autodetermine="true" picks the first
                         usable one when the robot has exactly one.
       AllowMulticast    "spdp" (the default here): discovery by multicast, data by unicast;
                         Wi-Fi multicast is slow and lossy, so data never uses it. Set
                         "false" and list every machine under Peers on networks that drop
                         multicast (many Wi-Fi access points, VPNs, cloud VMs).
       Peers             only needed without multicast: one Peer per other machine.
     Every machine (the robot, parallax-monitor, ROS 2 nodes with rmw_cyclonedds_cpp) must
     use the same domain id: ROS_DOMAIN_ID for ROS 2, --domain / DdsConfig::domain_id here.
     Use: CYCLONEDDS_URI=file:///etc/parallax/cyclonedds-network.xml, or DdsConfig. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface autodetermine="true" priority="default" multicast="default"/>
      </Interfaces>
      <AllowMulticast>spdp</AllowMulticast>
      <!-- keep datagrams below a typical Wi-Fi/VPN MTU so they are not IP-fragmented -->
      <MaxMessageSize>1400B</MaxMessageSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>
      <!-- <Peers><Peer address="192.0.2.10"/><Peer address="192.0.2.11"/></Peers> -->
    </Discovery>
  </Domain>
</CycloneDDS>
