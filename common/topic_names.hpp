#pragma once
/// The DDS topics' names, named once: the nodes, the launcher (which checks that a
/// keystore's grants allow them) and the tools take them from here. No DDS header.
#include <string>

namespace swarm::dds {

inline std::string sensing_topic(int robot_id) { return "swarm/sensing/" + std::to_string(robot_id); }
inline constexpr const char* kTickTopic = "swarm/tick";
inline constexpr const char* kCommandTopic = "swarm/command";
inline constexpr const char* kRobotStateTopic = "swarm/robot_state";
inline constexpr const char* kCoverageTopic = "swarm/coverage";
inline constexpr const char* kCoverageRelayTopic = "swarm/coverage_relay";
inline constexpr const char* kTargetsTopic = "swarm/targets";
inline constexpr const char* kEventsTopic = "swarm/events";
inline constexpr const char* kSnapshotTopic = "swarm/snapshot";
inline constexpr const char* kTruthTopic = "swarm/truth";
inline constexpr const char* kEStopTopic = "swarm/estop";
inline constexpr const char* kMissionTopic = "swarm/mission";
inline constexpr const char* kMissionAnswerTopic = "swarm/mission_answer";

}  // namespace swarm::dds
