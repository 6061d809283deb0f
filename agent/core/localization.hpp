#pragma once
/// Where the agent thinks it is. The only place that changes when the paper's local
/// coordinate system (step 1) replaces the mission-frame odometry of the simulator.
#include <vector>

#include "common/messages.hpp"
#include "common/types.hpp"

namespace swarm {

class Localization {
 public:
  virtual ~Localization() = default;
  /// Own pose in the swarm frame from this step's sensing.
  virtual Pose2 own_pose(const SensingFrame& sensing) const = 0;
  /// Positions of sensed objects (neighbours, targets) relative to the robot, in
  /// swarm-frame axes (m), from range-and-bearing readings in the robot frame.
  virtual std::vector<Vec2> offsets(const std::vector<RangeBearing>& readings, const Pose2& own) const = 0;
  /// Points where the proximity rays hit obstacles, relative to the robot (m, swarm-frame axes).
  virtual std::vector<Vec2> offsets(const std::vector<ObstacleReading>& readings, const Pose2& own) const = 0;
};

/// Odometry already in the mission frame (the simulator's default until the local
/// coordinate system lands): pass-through.
class MissionFrameLocalization final : public Localization {
 public:
  Pose2 own_pose(const SensingFrame& sensing) const override { return sensing.odometry; }
  std::vector<Vec2> offsets(const std::vector<RangeBearing>& readings, const Pose2& own) const override;
  std::vector<Vec2> offsets(const std::vector<ObstacleReading>& readings, const Pose2& own) const override;
};

}  // namespace swarm
