<?xml version="1.0" encoding="UTF-8" ?>
<!--
  QoS of swarm-bc (Fast DDS 2.9). Loaded by every node before any entity is created
  (swarm::dds::load_profiles); select another file with swarm_agent/swarm_world
  - -qos FILE or the SWARM_QOS_FILE environment variable.

  This default profile keeps all traffic on this host: UDPv4 restricted to 127.0.0.1,
  with unicast discovery over loopback (loopback has no multicast). For robots on a
  network, copy this file and change the transports.

  No shared memory: in Fast DDS 2.9.1 each shared-memory port is guarded by an
  interprocess mutex that is not robust, so a process killed while holding it (SIGKILL
  is how this system's failures are made) blocks every process that writes to that port
  for good; a killed world left 2 of 26 agents unable to discover its restart. UDP on
  loopback ran as fast (30 robots: 145 steps/s against 134 with shared memory, same
  build, one run each; scripts/bench speed). The swarm_shm descriptor below is kept for
  profiles that want it (add it to userTransports).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>swarm_shm</transport_id>
        <type>SHM</type>
        <segment_size>2097152</segment_size>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>swarm_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <!-- Unicast discovery reaches participant ids 0..119 (the world and 119 agents) of the domain on this host. -->
        <maxInitialPeersRange>120</maxInitialPeersRange>
      </transport_descriptor>
      <!-- Several hosts (profiles swarm_participant_lan and swarm_participant_ds_client):
           UDPv4 on every interface, or only on the host's address (swarm_* - -address, which
           also sets the unicast listening locators so that no multicast locator is made).
           A peer given as an address alone stands for participant ids 0..119 there. -->
      <transport_descriptor>
        <transport_id>swarm_udp_lan</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>120</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="swarm_participant" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>swarm_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
          <discovery_config>
            <!-- A killed process is dropped after 3 s (the default is 20 s); announcing every
                 second keeps discovery traffic low with tens of participants. -->
            <leaseDuration>
              <sec>3</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>1</sec>
            </leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!-- lan: UDP unicast to initial peers (- -peers, made by swarm_launch from the host
         manifest: each participant's address and discovery port), no multicast, since
         multicast is unreliable on Wi-Fi. Same leases as above. -->
    <participant profile_name="swarm_participant_lan">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>swarm_udp_lan</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <leaseDuration>
              <sec>3</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>1</sec>
            </leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!-- discovery-server: every participant a client of fast-discovery-server(s)
         (- -discovery-servers ADDR:PORT, server ids 0 and 1 in that order). UDP only: with
         shared memory too, some clients never matched all endpoints (docs/hosts.md). -->
    <participant profile_name="swarm_participant_ds_client">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>swarm_udp_lan</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <leaseDuration>
              <sec>3</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>1</sec>
            </leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!-- Lockstep data of the world (tick, sensing): reliable, late joiners get the last. -->
    <data_writer profile_name="world_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>4</depth>
        </historyQos>
        <!-- Keyed by robot id: the default of 10 instances would drop robots 10 and up. -->
        <resourceLimitsQos>
          <max_samples>4096</max_samples>
          <max_instances>1024</max_instances>
          <max_samples_per_instance>4</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <!-- No heartbeat after each sample. In 2.9.1 a KEEP_LAST writer whose oldest samples
             leave the history before they were acknowledged (every writer here, at 100
             steps per second and a 1 s heartbeat) sends one with every sample, and each
             reader answers with an ACKNACK: two more messages per sample. -->
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
      </qos>
      <!-- A lost sample is repaired within 1 s (the default heartbeat is 3 s). Each
           periodic heartbeat goes to every matched reader and is answered by an
           acknowledgement; at 200 ms they cost about 15-40 % of the lockstep speed at
           30 robots on 2 cores (README, "Lockstep speed"), and on shared memory nothing
           is lost. -->
      <times>
        <heartbeatPeriod>
          <sec>1</sec>
          <nanosec>0</nanosec>
        </heartbeatPeriod>
        <!-- The default of 0 re-arms a timer of the writer's event thread for every
             sample sent to a reader, waking that thread once per delivery; 1 s (the
             heartbeat period) re-arms it at most once a second per reader. A NACK of a
             sample sent less than 1 s ago is ignored: a loss is still repaired within
             about 2 s. -->
        <nackSupressionDuration>
          <sec>1</sec>
          <nanosec>0</nanosec>
        </nackSupressionDuration>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>

    <!--
      The data writers of an agent (command, coverage, targets): no liveliness lease.
      In 2.9.1 a MANUAL_BY_TOPIC lease re-arms a timer on both sides for every sample
      (LivelinessManager cancels and restarts it, two wake-ups of the event thread per
      sample and reader): at 30 robots that was about 70 of 376 context switches per
      step. The lease rides on robot_state instead (agent_alive_writer below).
    -->
    <!-- 64 samples per robot: a resumed world (swarm_world started to resume) takes the commands
         it did not journal yet from this history (its checkpoint period is below 64). -->
    <data_writer profile_name="agent_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>64</depth>
        </historyQos>
        <!-- Keyed by robot id: the default of 10 instances would drop robots 10 and up. -->
        <resourceLimitsQos>
          <max_samples>65536</max_samples>
          <max_instances>1024</max_instances>
          <max_samples_per_instance>64</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
      </qos>
      <!-- A lost sample is repaired within 1 s (the default heartbeat is 3 s). Each
           periodic heartbeat goes to every matched reader and is answered by an
           acknowledgement; at 200 ms they cost about 15-40 % of the lockstep speed at
           30 robots on 2 cores (README, "Lockstep speed"), and on shared memory nothing
           is lost. -->
      <times>
        <heartbeatPeriod>
          <sec>1</sec>
          <nanosec>0</nanosec>
        </heartbeatPeriod>
        <!-- The default of 0 re-arms a timer of the writer's event thread for every
             sample sent to a reader, waking that thread once per delivery; 1 s (the
             heartbeat period) re-arms it at most once a second per reader. A NACK of a
             sample sent less than 1 s ago is ignored: a loss is still repaired within
             about 2 s. -->
        <nackSupressionDuration>
          <sec>1</sec>
          <nanosec>0</nanosec>
        </nackSupressionDuration>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>

    <!--
      The robot_state writer of an agent: its liveliness says the robot's process is
      alive. The same as agent_writer but for the lease (2.9 profiles cannot inherit).
      MANUAL_BY_TOPIC with a 1 s lease, asserted by the agent every 500 ms:
      AUTOMATIC and MANUAL_BY_PARTICIPANT keep a killed writer alive while other
      writers talk in 2.9.1 (upstream issue 4373).
    -->
    <data_writer profile_name="agent_alive_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>8</depth>
        </historyQos>
        <!-- Keyed by robot id: the default of 10 instances would drop robots 10 and up. -->
        <resourceLimitsQos>
          <max_samples>8192</max_samples>
          <max_instances>1024</max_instances>
          <max_samples_per_instance>8</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration>
            <sec>1</sec>
          </lease_duration>
        </liveliness>
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
      </qos>
      <!-- A lost sample is repaired within 1 s (the default heartbeat is 3 s). Each
           periodic heartbeat goes to every matched reader and is answered by an
           acknowledgement; at 200 ms they cost about 15-40 % of the lockstep speed at
           30 robots on 2 cores (README, "Lockstep speed"), and on shared memory nothing
           is lost. -->
      <times>
        <heartbeatPeriod>
          <sec>1</sec>
          <nanosec>0</nanosec>
        </heartbeatPeriod>
        <!-- The default of 0 re-arms a timer of the writer's event thread for every
             sample sent to a reader, waking that thread once per delivery; 1 s (the
             heartbeat period) re-arms it at most once a second per reader. A NACK of a
             sample sent less than 1 s ago is ignored: a loss is still repaired within
             about 2 s. -->
        <nackSupressionDuration>
          <sec>1</sec>
          <nanosec>0</nanosec>
        </nackSupressionDuration>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>

    <data_reader profile_name="world_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>8</depth>
        </historyQos>
        <!-- Keyed by robot id: the default of 10 instances would drop robots 10 and up. -->
        <resourceLimitsQos>
          <max_samples>8192</max_samples>
          <max_instances>1024</max_instances>
          <max_samples_per_instance>8</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- Readers of agent data (command, coverage, targets). -->
    <data_reader profile_name="agent_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>64</depth>
        </historyQos>
        <!-- Keyed by robot id: the default of 10 instances would drop robots 10 and up. -->
        <resourceLimitsQos>
          <max_samples>65536</max_samples>
          <max_instances>1024</max_instances>
          <max_samples_per_instance>64</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- Readers of robot_state: the same lease as agent_alive_writer; on_liveliness_changed
         reports a dead peer. -->
    <data_reader profile_name="agent_alive_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>8</depth>
        </historyQos>
        <!-- Keyed by robot id: the default of 10 instances would drop robots 10 and up. -->
        <resourceLimitsQos>
          <max_samples>8192</max_samples>
          <max_instances>1024</max_instances>
          <max_samples_per_instance>8</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration>
            <sec>1</sec>
          </lease_duration>
        </liveliness>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!--
      The same pair for missions past 119 robots (common/discovery_timing.hpp,
      robot_liveliness_for): a 10 s lease, asserted every 2 s. With 1 s, at step 0 of a
      200-agent run on 2 cores (every agent then writes its state to every peer and starts
      asserting, 80 000 assertions a second) leases of live agents expired and the world
      declared them dead (one run, 2026-12-24, docs/hosts.md).
    -->
    <data_writer profile_name="agent_alive_writer_large">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>8</depth>
        </historyQos>
        <!-- Keyed by robot id: the default of 10 instances would drop robots 10 and up. -->
        <resourceLimitsQos>
          <max_samples>8192</max_samples>
          <max_instances>1024</max_instances>
          <max_samples_per_instance>8</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration>
            <sec>10</sec>
          </lease_duration>
        </liveliness>
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
      </qos>
      <!-- A lost sample is repaired within 1 s (the default heartbeat is 3 s). Each
           periodic heartbeat goes to every matched reader and is answered by an
           acknowledgement; at 200 ms they cost about 15-40 % of the lockstep speed at
           30 robots on 2 cores (README, "Lockstep speed"), and on shared memory nothing
           is lost. -->
      <times>
        <heartbeatPeriod>
          <sec>1</sec>
          <nanosec>0</nanosec>
        </heartbeatPeriod>
        <!-- The default of 0 re-arms a timer of the writer's event thread for every
             sample sent to a reader, waking that thread once per delivery; 1 s (the
             heartbeat period) re-arms it at most once a second per reader. A NACK of a
             sample sent less than 1 s ago is ignored: a loss is still repaired within
             about 2 s. -->
        <nackSupressionDuration>
          <sec>1</sec>
          <nanosec>0</nanosec>
        </nackSupressionDuration>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>

    <data_reader profile_name="agent_alive_reader_large">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>8</depth>
        </historyQos>
        <!-- Keyed by robot id: the default of 10 instances would drop robots 10 and up. -->
        <resourceLimitsQos>
          <max_samples>8192</max_samples>
          <max_instances>1024</max_instances>
          <max_samples_per_instance>8</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration>
            <sec>10</sec>
          </lease_duration>
        </liveliness>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- True poses of robot bridges (motion capture; swarm/truth): the observer sweeps each
         robot's path through every one of them, so reliable, with a few periods of history
         per robot; none for late joiners (volatile). -->
    <data_writer profile_name="truth_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>32</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>32768</max_samples>
          <max_instances>1024</max_instances>
          <max_samples_per_instance>32</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
      </qos>
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>200000000</nanosec>
        </heartbeatPeriod>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="truth_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>32</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>32768</max_samples>
          <max_instances>1024</max_instances>
          <max_samples_per_instance>32</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- The swarm's e-stop (swarm/estop): reliable, and a bridge that starts late gets the
         latest state (transient-local, one sample). -->
    <data_writer profile_name="estop_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
    </data_writer>
    <data_reader profile_name="estop_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
    </data_reader>
  </profiles>
</dds>
