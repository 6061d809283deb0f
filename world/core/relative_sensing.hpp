#pragma once
/// What a robot senses without a global frame (localization { mode: RELATIVE },
/// docs/localization.md): odometry in its own start frame that drifts, noisy range and
/// bearing to the robots and markers within the ranging range, and commands taken in its
/// odometry frame. The world's model of it, with the log of the agents' pose errors.
/// Every draw comes from a counter keyed by (seed, robot, step, kind): the same readings
/// in any call order, so lockstep runs stay a pure function of scenario and seed.
#include <cstdint>
#include <vector>

#include "common/messages.hpp"
#include "common/mission.hpp"
#include "common/summary.hpp"
#include "common/types.hpp"

namespace swarm {

/// The exact range (m) and bearing (rad, the robot's frame) from pose `from` to point `to`.
RangeBearing measure(const Pose2& from, const Vec2& to, int id);

class RelativeSensing {
 public:
  /// Draws each robot's start heading (rad, mission frame) from the seed.
  RelativeSensing(const MissionConfig& mission, int robots);

  /// Robot `id`'s heading at the start (rad, mission frame).
  double start_heading(RobotId id) const { return start_headings_.at(id); }
  /// Robot `id`'s odometry pose now (m, rad; its start frame, drift included).
  const Pose2& odometry(RobotId id) const { return odometry_.at(id); }

  /// Turns the frame the world sensed for robot `id` (true pose `truth`, mission-frame
  /// odometry, noiseless readings) into what the robot senses: its odometry, the readings
  /// with noise, and the robots (`robots`: true poses of the live ones, by id; others
  /// left out by the caller) and markers within the ranging range.
  void sense(SensingFrame& frame, const Pose2& truth, const std::vector<std::pair<RobotId, Vec2>>& robots) const;

  /// The velocity (m per step, mission frame) that a command `velocity` in robot `id`'s
  /// odometry frame drives: its motors turn it by the heading it believes it has.
  Vec2 to_mission(RobotId id, const Vec2& velocity, const Pose2& truth) const;

  /// Robot `id` moved from `before` to `after` (true poses) at the step `step`: its
  /// odometry integrates the motion in its body frame, with noise if it moved.
  void moved(RobotId id, Step step, const Pose2& before, const Pose2& after);

  /// The robots' start positions (m): how many each ranges, for the summary.
  void note_starts(const std::vector<Vec2>& starts);

  /// An agent held `estimate` (mission frame) at step `step` when its robot stood at `truth`.
  void record_estimate(Step step, const Pose2& estimate, const Pose2& truth);

  /// The errors recorded so far.
  PoseErrorSummary summary() const;

 private:
  /// A standard normal draw keyed by (robot, step, kind, index).
  double normal(RobotId id, Step step, std::uint64_t kind, std::uint64_t index) const;

  std::uint64_t seed_;
  NoiseSpec noise_;
  std::vector<Vec2> markers_;
  double range_;
  std::vector<double> start_headings_;
  std::vector<Pose2> odometry_;
  /// Position errors (m) and heading errors (deg) at step 0 (the agreed frame) and at every step after it.
  std::vector<double> start_errors_;
  double start_heading_error_max_ = 0.0;
  double start_ranged_mean_ = 0.0;
  std::vector<double> run_errors_;
  std::vector<double> run_heading_errors_;
};

}  // namespace swarm
