<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Profile of the fast-discovery-server processes swarm_launch starts (-x this file; its
  -i, -l, -p and -b arguments set the rest). UDP only, as the clients' profile
  (swarm_participant_ds_client in swarm_profiles.xml).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>ds_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="swarm_discovery_server" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>ds_udp</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SERVER</discoveryProtocol>
            <!-- A long lease: a server busy with a hundred clients may not announce itself in
                 time, and clients that drop it start their discovery over (the clients'
                 own lease grows with the mission, common/discovery_timing.hpp). A killed
                 server is restarted by swarm_launch from its backup, with the same
                 identity, so the clients never need to drop it. -->
            <leaseDuration>
              <sec>30</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>5</sec>
            </leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
