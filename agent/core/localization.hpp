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

/// A peer this robot ranged, and where that peer believes it is.
struct PeerSighting {
  Vec2 position{0.0, 0.0};  ///< m, swarm frame: the peer's estimate
  double sigma = 0.0;       ///< m: the peer's position sigma
  RangeBearing reading;     ///< this robot's range and bearing to the peer
};

/// Odometry from (0, 0, 0) in the robot's own frame, carried into the swarm frame from the
/// start the swarm agreed on, by an extended Kalman filter over the pose (x, y, heading):
/// each step predicts from the odometry's motion (its slip sigmas per step moved), then
/// takes the range and bearing of every marker in view, and at exchange steps those of
/// the peers it ranges (correct()), a peer's own sigma added to the reading's. Range and
/// bearing readings fix the heading as well as the position, so a robot that sees one
/// marker or one peer is still corrected. Commands go out in odometry axes.
class RelativeLocalization final : public Localization {
 public:
  /// @param markers the markers' surveyed places (m, mission frame)
  /// @param noise the sensing's sigmas (ranging, and the odometry's per step moved)
  RelativeLocalization(std::vector<Vec2> markers, const NoiseSpec& noise);
  /// The robot's start in the agreed frame, when its odometry read `odometry`; its
  /// sigmas are the ranging's (the frame's error is of that order).
  void set_start(const Pose2& start, const Pose2& odometry);
  /// set_start was called: the swarm agreed on its frame.
  bool placed() const { return placed_; }
  Pose2 own_pose(const SensingFrame& sensing) override;
  /// The pose after the peers' readings (in their order), from the last own_pose.
  Pose2 correct(const std::vector<PeerSighting>& sightings);
  Vec2 to_robot_axes(const Vec2& velocity) const override;
  /// Standard deviation (m) of the position along its most uncertain axis.
  double position_sigma() const;
  /// Standard deviation (rad) of the heading.
  double heading_sigma() const;

 private:
  /// One EKF update by a range and bearing reading of a point at `point` (m, swarm frame)
  /// whose own position has variance `point_variance` (m^2, per axis).
  void update(const Vec2& point, double point_variance, const RangeBearing& reading);

  std::vector<Vec2> markers_;
  double range_sigma_;    ///< m
  double bearing_sigma_;  ///< rad
  double odometry_sigma_;
  double heading_step_sigma_;
  bool placed_ = false;
  Pose2 last_odometry_;
  Pose2 estimate_;
  /// Covariance of (x m, y m, heading rad).
  Eigen::Matrix3d covariance_ = Eigen::Matrix3d::Zero();
};

}  // namespace swarm
