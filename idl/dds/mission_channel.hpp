#pragma once
/// A mission by DDS: the launcher publishes the scenario (durable), and agents that await
/// one (swarm_agent --await-mission, started at boot on a robot computer) check it and
/// answer with their build's version. No scenario file is needed on the robot.
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "idl/dds/dds_node.hpp"
#include "swarmPubSubTypes.h"

namespace swarm::dds {

/// The build's version a mission must match: project version and wire protocol (the
/// topics and types of idl/dds/swarm.idl). Two builds of one version speak alike.
std::string build_version();

struct MissionAnswerSeen {
  std::string version;
  bool accepted = false;
  std::string reason;
};

/// The launcher's side: publishes one mission and collects the answers.
class MissionPublisher {
 public:
  /// @param version what the mission says it is for (build_version(); tests pretend otherwise)
  /// @throws std::runtime_error if the entities cannot be created.
  MissionPublisher(int domain, const std::string& scenario_bytes, const std::string& version);
  ~MissionPublisher();
  MissionPublisher(const MissionPublisher&) = delete;
  MissionPublisher& operator=(const MissionPublisher&) = delete;

  std::uint64_t mission_id() const { return mission_id_; }
  /// The answers so far, by robot (answers to another mission are left out).
  std::map<int, MissionAnswerSeen> answers();

 private:
  Waker waker_;
  Participant participant_;
  Inbox<swarm_dds::MissionAnswer> inbox_;
  std::uint64_t mission_id_ = 0;
  std::map<int, MissionAnswerSeen> answers_;
};

/// A mission as an awaiting agent got it.
struct MissionOffer {
  std::uint64_t mission_id = 0;
  std::string version;
  std::string scenario_bytes;
};

/// The agent's side: waits for the mission and answers it. Its participant (an automatic
/// id) is gone once this object is: the agent then runs the mission with its own.
class MissionInbox {
 public:
  /// @throws std::runtime_error if the entities cannot be created.
  MissionInbox(int domain, int robot);
  ~MissionInbox();
  MissionInbox(const MissionInbox&) = delete;
  MissionInbox& operator=(const MissionInbox&) = delete;

  /// Waits up to `timeout` (or until `stop` is set) for a mission.
  std::optional<MissionOffer> wait(std::chrono::milliseconds timeout, const std::atomic<bool>& stop);
  /// Answers `offer` and waits (at most 5 s) until the launcher has the answer.
  void answer(const MissionOffer& offer, bool accepted, const std::string& reason);

 private:
  int robot_;
  Waker waker_;
  Participant participant_;
  Inbox<swarm_dds::MissionAnnouncement> inbox_;
  eprosima::fastdds::dds::DataWriter* answers_ = nullptr;
};

}  // namespace swarm::dds
