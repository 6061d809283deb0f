#include "agent/core/health_monitor.hpp"

#include <algorithm>

namespace swarm {

void HealthMonitor::observe_motion(const Vec2& command, const Vec2& before, const Vec2& now) {
  const bool motionless = command.norm() >= kMinCommand && (now - before).norm() < 1e-9;
  motionless_steps_ = motionless ? motionless_steps_ + 1 : 0;
  if (motionless_steps_ >= kMotorFailureSteps) disabled_ = true;
}

void HealthMonitor::check_sensor(RobotId self, Step step, const Vec2& own,
                                 const std::vector<std::optional<Vec2>>& positions,
                                 const std::vector<Step>& position_steps, const std::vector<bool>& out,
                                 const std::vector<RangeBearing>& neighbours, double reach) {
  if (disabled_ || positions.empty()) return;
  for (std::size_t j = 0; j < positions.size(); ++j) {
    if (j == self || out[j] || !positions[j] || position_steps[j] != step) continue;
    if ((*positions[j] - own).norm() > reach) continue;
    const bool seen = std::any_of(neighbours.begin(), neighbours.end(),
                                  [&](const RangeBearing& n) { return n.id == static_cast<int>(j); });
    if (seen) continue;
    if (++unseen_peer_exchanges_ >= kBlindAfterExchanges) disabled_ = true;
    return;
  }
}

}  // namespace swarm
