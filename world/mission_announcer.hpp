#pragma once
/// The world's side of a mission by DDS (swarm_world --publish-mission): publishes the
/// mission to agents that await one and logs each answer; a refusal stops the run.
#include <atomic>
#include <functional>
#include <set>
#include <string>
#include <thread>

#include "idl/dds/mission_channel.hpp"

namespace swarm {

class MissionAnnouncer {
 public:
  /// @param on_refused called (from its thread) with "robot 3 refused the mission: why"
  /// @throws std::runtime_error if the DDS entities cannot be made.
  MissionAnnouncer(int domain, const std::string& scenario_bytes, const std::string& version, int robots,
                   std::function<void(const std::string&)> on_refused);
  ~MissionAnnouncer();
  MissionAnnouncer(const MissionAnnouncer&) = delete;
  MissionAnnouncer& operator=(const MissionAnnouncer&) = delete;

  /// The first refusal ("" if none).
  std::string refusal() const;

 private:
  void watch();

  dds::MissionPublisher publisher_;
  int robots_;
  std::function<void(const std::string&)> on_refused_;
  std::set<int> answered_;
  mutable std::mutex mutex_;
  std::string refusal_;
  std::atomic<bool> done_{false};
  std::thread thread_;
};

}  // namespace swarm
