#pragma once
/// Where the agent thinks it is (docs/localization.md). MISSION: the world gives the pose
/// in the mission frame. RELATIVE (the paper's step 1): odometry in the robot's own
/// frame, placed in the frame the swarm agreed on at the start (agree_frame) and
/// corrected from the markers in view.
#include <vector>

#include "agent/core/swarm_frame.hpp"
#include "common/messages.hpp"
#include "common/types.hpp"

namespace swarm {

class Localization {
 public:
  virtual ~Localization() = default;
  /// Own pose in the swarm frame from this step's sensing (m, rad).
  virtual Pose2 own_pose(const SensingFrame& sensing) = 0;
  /// Positions of sensed objects (neighbours, targets) relative to the robot, in
  /// swarm-frame axes (m), from range-and-bearing readings in the robot frame.
  std::vector<Vec2> offsets(const std::vector<RangeBearing>& readings, const Pose2& own) const;
  /// Points where the proximity rays hit obstacles, relative to the robot (m, swarm-frame axes).
  std::vector<Vec2> offsets(const std::vector<ObstacleReading>& readings, const Pose2& own) const;
  /// A velocity in swarm-frame axes (m per step) in the axes the robot takes its commands in.
  virtual Vec2 to_robot_axes(const Vec2& velocity) const { return velocity; }
};

/// Odometry in the mission frame (the simulator's, with localization { mode: MISSION }): pass-through.
class MissionFrameLocalization final : public Localization {
 public:
  Pose2 own_pose(const SensingFrame& sensing) override { return sensing.odometry; }
};

/// Odometry from (0, 0, 0) in the robot's own frame. Its pose in the swarm frame is the
/// odometry carried by `odometry_in_swarm`, the odometry frame's place in the swarm
/// frame: first the start the swarm agreed on, then moved each step by `marker_gain` of
/// the way to where the markers in view put the robot. Commands go out in odometry axes.
class RelativeLocalization final : public Localization {
 public:
  /// @param markers the markers' surveyed places (m, mission frame)
  RelativeLocalization(std::vector<Vec2> markers, FrameNoise noise, double marker_gain);
  /// The robot's start in the agreed frame, when its odometry read `odometry`.
  void set_start(const Pose2& start, const Pose2& odometry);
  /// set_start was called: the swarm agreed on its frame.
  bool placed() const { return placed_; }
  Pose2 own_pose(const SensingFrame& sensing) override;
  Vec2 to_robot_axes(const Vec2& velocity) const override;

 private:
  std::vector<Vec2> markers_;
  FrameNoise noise_;
  double marker_gain_;
  bool placed_ = false;
  Pose2 odometry_in_swarm_;
};

}  // namespace swarm
