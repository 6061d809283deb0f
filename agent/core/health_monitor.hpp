#pragma once
/// A robot's own hardware, as its agent can judge it (no one tells it): its motors
/// failed when, commanded to move, it stayed exactly where it was for kMotorFailureSteps
/// steps in a row; its sensor is blind when at kBlindAfterExchanges exchanges a peer well
/// within the proximity range, by that peer's own delta of that step, was not among its
/// readings. Either way it is disabled for good: it holds still and says so in its deltas.
#include <optional>
#include <vector>

#include "common/messages.hpp"

namespace swarm {

class HealthMonitor {
 public:
  static constexpr int kMotorFailureSteps = 10;
  /// Commands below this (m per step) do not count as asking to move.
  static constexpr double kMinCommand = 1e-3;
  static constexpr int kBlindAfterExchanges = 2;

  /// The robot moved from `before` to `now` (m) after it was commanded `command` (m per step).
  void observe_motion(const Vec2& command, const Vec2& before, const Vec2& now);
  /// At an exchange step `step`: the robot at `own`, with the peers' positions of their
  /// deltas (`positions`, `position_steps` by robot id; `out` true for robots out of the
  /// search), sensed `neighbours`; a peer within `reach` (m) that it did not sense counts.
  void check_sensor(RobotId self, Step step, const Vec2& own, const std::vector<std::optional<Vec2>>& positions,
                    const std::vector<Step>& position_steps, const std::vector<bool>& out,
                    const std::vector<RangeBearing>& neighbours, double reach);
  bool disabled() const { return disabled_; }

 private:
  bool disabled_ = false;
  int motionless_steps_ = 0;
  int unseen_peer_exchanges_ = 0;
};

}  // namespace swarm
