#pragma once
/// RTPS participant ids of a mission's processes. Fixed ids let unicast discovery reach
/// every participant at a known port (7400 + 250 domain + 10 + 2 id), and let a reader
/// tell which robot a writer belongs to (idl/dds/dds_node.hpp). The RTPS port scheme
/// allows 0..119 per domain and host; -1 (automatic) beyond.
namespace swarm {

/// The world 0, agent i i+1.
inline int world_participant_id() { return 0; }
inline int agent_participant_id(int robot_id) { return robot_id + 1 <= 119 ? robot_id + 1 : -1; }
/// Robot bridges on one host (swarm_bridge_sim): 60 + i for robots 0..58, whose agents
/// keep 1..59; the observer takes the world's id (it stands in for the world).
inline constexpr int kFirstBridgeParticipantId = 60;
inline int bridge_participant_id(int robot_id) {
  return robot_id + kFirstBridgeParticipantId <= 119 && robot_id + 1 < kFirstBridgeParticipantId
             ? robot_id + kFirstBridgeParticipantId
             : -1;
}
inline int observer_participant_id() { return world_participant_id(); }

/// RTPS well-known unicast ports of a participant (Fast DDS's defaults: port base 7400,
/// domain gain 250, participant gain 2): discovery (metatraffic) and user data.
inline int discovery_unicast_port(int domain, int participant_id) { return 7400 + 250 * domain + 2 * participant_id + 10; }
inline int user_unicast_port(int domain, int participant_id) { return 7400 + 250 * domain + 2 * participant_id + 11; }

}  // namespace swarm
