#pragma once
#include <string>

/// RTPS participant ids of a mission's processes. Fixed ids let unicast discovery reach
/// every participant at a known port (7400 + 250 domain + 10 + 2 id), and let a reader
/// tell which robot a writer belongs to (idl/dds/dds_node.hpp). Unicast initial peers
/// reach ids 0..kMaxUnicastPeerId (the transports' maxInitialPeersRange). A participant
/// of a higher id announces itself to those, so they find it, but two of them would never
/// hear each other: every participant of a mission that has them also takes their ports
/// as initial peers (ids_past_unicast_range). Ids past 119 take the ports of the next
/// domain (250 apart), which swarm_launch then locks too.
namespace swarm {

/// The highest participant id an initial peer given as an address alone reaches
/// (maxInitialPeersRange 120 in deploy/qos/swarm_profiles.xml).
inline constexpr int kMaxUnicastPeerId = 119;
/// The most robots whose bridges take the fixed ids 60 + i (their agents keeping 1..59).
inline constexpr int kMaxRobotsForLowBridgeIds = 59;

/// The world 0, agent i i+1.
inline int world_participant_id() { return 0; }
inline int agent_participant_id(int robot_id) { return robot_id + 1; }
/// Participant names: the peers know each other by them (discovery reports, static
/// endpoint plans, repair requests).
inline constexpr const char* kWorldParticipantName = "swarm_world";
inline std::string agent_participant_name(int robot_id) { return "swarm_agent_" + std::to_string(robot_id); }
inline std::string bridge_participant_name(int robot_id) { return "swarm_bridge_" + std::to_string(robot_id); }
inline constexpr const char* kObserverParticipantName = "swarm_observe";
inline constexpr const char* kEStopParticipantName = "swarm_estop";
inline constexpr const char* kLauncherParticipantName = "swarm_launch";
/// A robot computer's agent while it waits for its mission (swarm_agent --await-mission).
inline constexpr const char* kAwaitingSuffix = "_awaiting";
inline std::string awaiting_agent_participant_name(int robot_id) { return agent_participant_name(robot_id) + kAwaitingSuffix; }
/// The DDS-Security enclave of a participant (docs/security.md): its own name, except that
/// an agent awaiting its mission holds its robot's.
inline std::string enclave_of_participant(const std::string& participant_name) {
  const std::string suffix = kAwaitingSuffix;
  if (participant_name.size() > suffix.size() &&
      participant_name.compare(participant_name.size() - suffix.size(), suffix.size(), suffix) == 0) {
    return participant_name.substr(0, participant_name.size() - suffix.size());
  }
  return participant_name;
}
/// Robot bridges (swarm_bridge_sim): 60 + i while the mission has at most 59 robots (the
/// ids of the tests and examples), else after every agent: robots + 1 + i.
inline constexpr int kFirstBridgeParticipantId = 60;
inline int bridge_participant_id(int robot_id, int robots) {
  return robots <= kMaxRobotsForLowBridgeIds ? kFirstBridgeParticipantId + robot_id : robots + 1 + robot_id;
}
/// The observer takes the world's id (it stands in for the world).
inline int observer_participant_id() { return world_participant_id(); }
/// The highest id a mission of `robots` robots uses (with bridges or without).
inline int highest_participant_id(int robots, bool bridges) {
  return bridges ? bridge_participant_id(robots - 1, robots) : agent_participant_id(robots - 1);
}

/// Participant ids first..last (none when last < first).
struct ParticipantIdRange {
  int first = 0;
  int last = -1;
};
/// The ids past kMaxUnicastPeerId of a mission of `participants` processes on one domain
/// (mission_participants): they are contiguous up to participants - 1, since past 59
/// robots the bridges follow the agents (bridge_participant_id).
inline ParticipantIdRange ids_past_unicast_range(int participants) { return {kMaxUnicastPeerId + 1, participants - 1}; }
/// RTPS well-known unicast ports of a participant (Fast DDS's defaults: port base 7400,
/// domain gain 250, participant gain 2): discovery (metatraffic) and user data.
inline int discovery_unicast_port(int domain, int participant_id) { return 7400 + 250 * domain + 2 * participant_id + 10; }
inline int user_unicast_port(int domain, int participant_id) { return 7400 + 250 * domain + 2 * participant_id + 11; }
inline constexpr int kHighestUdpPort = 65535;
/// The domains whose port ranges the ids 0..highest_id of `domain` reach (domain itself
/// and, past id 119, the next ones).
inline int last_domain_of_ports(int domain, int highest_id) { return domain + (2 * highest_id + 11) / 250; }
/// UDP ports first..last.
struct PortRange {
  int first = 0;
  int last = -1;
  bool overlaps(const PortRange& other) const { return first <= other.last && other.first <= last; }
};
/// The ports participant ids 0..highest_id of `domain` listen on: the domain's multicast
/// discovery port (7400 + 250 domain) up to the highest id's user unicast port.
inline PortRange mission_ports(int domain, int highest_id) {
  return {7400 + 250 * domain, user_unicast_port(domain, highest_id)};
}
/// Why participant ids 0..highest_id cannot run on `domain` (their ports pass 65535), or empty.
inline std::string participant_ports_problem(int domain, int highest_id) {
  const int port = user_unicast_port(domain, highest_id);
  if (port <= kHighestUdpPort) return {};
  return "participant id " + std::to_string(highest_id) + " on DDS domain " + std::to_string(domain) +
         " needs UDP port " + std::to_string(port) + " (> " + std::to_string(kHighestUdpPort) +
         "): use a lower domain or fewer robots";
}

}  // namespace swarm
