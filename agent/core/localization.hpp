#pragma once
/// Where the agent thinks it is (docs/localization.md). MISSION: the world gives the pose
/// in the mission frame. RELATIVE (the paper's step 1): odometry in the robot's own
/// frame, placed in the frame the swarm agreed on at the start (agree_frame) and
/// corrected from the markers in view.
#include <vector>

#include "agent/core/swarm_frame.hpp"
#include "common/messages.hpp"
#include "common/mission.hpp"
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

/// Where a peer's estimate and the range and bearing to it put this robot.
struct PositionFix {
  Vec2 position{0.0, 0.0};  ///< m, swarm frame
  double variance = 0.0;    ///< m^2: the peer's and the reading's
};

/// Odometry from (0, 0, 0) in the robot's own frame. Its pose in the swarm frame is the
/// odometry carried by the odometry frame's place in the swarm frame: first the start
/// the swarm agreed on, then moved each step by `marker_gain` of the way to where the
/// markers in view put the robot, and by the peers it ranges (correct()) as their
/// variances and its own weigh (a scalar Kalman update of the position). Commands go out
/// in odometry axes.
class RelativeLocalization final : public Localization {
 public:
  /// @param markers the markers' surveyed places (m, mission frame)
  /// @param noise the sensing's sigmas (ranging, and the odometry's per step moved)
  RelativeLocalization(std::vector<Vec2> markers, const NoiseSpec& noise, double marker_gain);
  /// The robot's start in the agreed frame, when its odometry read `odometry`.
  void set_start(const Pose2& start, const Pose2& odometry);
  /// set_start was called: the swarm agreed on its frame.
  bool placed() const { return placed_; }
  Pose2 own_pose(const SensingFrame& sensing) override;
  /// The pose after the fixes (in their order), from the last own_pose.
  Pose2 correct(const std::vector<PositionFix>& fixes);
  Vec2 to_robot_axes(const Vec2& velocity) const override;
  /// Standard deviations the robot gives its position (m) and heading (rad).
  double position_sigma() const;
  double heading_sigma() const;
  /// The variance (m^2) of a fix from a peer at `range` (m) whose position has `peer_sigma` (m).
  double fix_variance(double range, double peer_sigma) const;

 private:
  std::vector<Vec2> markers_;
  FrameNoise ranging_;
  double odometry_sigma_;
  double heading_sigma_;
  double marker_gain_;
  bool placed_ = false;
  Pose2 odometry_in_swarm_;
  Pose2 last_odometry_;
  Pose2 estimate_;
  double variance_ = 0.0;          ///< m^2, position
  double heading_variance_ = 0.0;  ///< rad^2
};

}  // namespace swarm
