#include "world/mission_announcer.hpp"

#include <spdlog/spdlog.h>

#include <chrono>

namespace swarm {

MissionAnnouncer::MissionAnnouncer(int domain, const std::string& scenario_bytes, const std::string& version,
                                   int robots, std::function<void(const std::string&)> on_refused)
    : publisher_(domain, scenario_bytes, version), robots_(robots), on_refused_(std::move(on_refused)) {
  spdlog::info("world: published mission {:016x} for {} ({} bytes) to agents that await one", publisher_.mission_id(),
               version, scenario_bytes.size());
  thread_ = std::thread([this] { watch(); });
}

MissionAnnouncer::~MissionAnnouncer() {
  done_ = true;
  if (thread_.joinable()) thread_.join();
}

std::string MissionAnnouncer::refusal() const {
  std::lock_guard lock(mutex_);
  return refusal_;
}

void MissionAnnouncer::watch() {
  while (!done_) {
    for (const auto& [robot, answer] : publisher_.answers()) {
      if (!answered_.insert(robot).second) continue;
      if (answer.accepted) {
        spdlog::info("world: robot {} took the mission ({})", robot, answer.version);
        continue;
      }
      const std::string what =
          "robot " + std::to_string(robot) + " (" + answer.version + ") refused the mission: " + answer.reason;
      spdlog::error("world: {}", what);
      {
        std::lock_guard lock(mutex_);
        if (refusal_.empty()) refusal_ = what;
      }
      if (on_refused_) on_refused_(what);
    }
    if (static_cast<int>(answered_.size()) >= robots_) break;  // every robot answered
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

}  // namespace swarm
