#pragma once
/// What one agent knows of the targets (Algorithm 2's input), apart from the rest of the
/// agent: the earliest sighting of each target (the "known" targets, reported once on
/// `targets`), the sightings shared at exchanges (the two latest steps per target, for a
/// constant-velocity prediction), what the robot senses itself now, and the target
/// bodies it keeps clear of. Pure and fed in the agent's step order: two agents that
/// merged the same reports and deltas hold the same shared state, whatever the order.
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "agent/core/controller.hpp"
#include "common/messages.hpp"
#include "common/mission.hpp"

namespace swarm {

/// A target reading turned into the mission frame's axes: `offset` (m) from the robot.
struct TargetOffset {
  int id = 0;
  Vec2 offset{0.0, 0.0};
};

/// Where a robot that lost its target searches for it.
struct LostTargetSearch {
  /// Where it was last seen (m, swarm frame).
  Vec2 centre{0.0, 0.0};
  /// How far it can have gone since (m).
  double radius = 0.0;
};

class TargetTracker {
 public:
  /// Steps a target's last shared sighting is extrapolated at most (predicted()).
  static constexpr Step kMaxPredictionSteps = 100;
  /// A target nobody has reported for this many steps (3 exchanges at K = 10) is lost for
  /// the robots that reach its predicted position without seeing it: they search for it.
  static constexpr Step kLostAfterSteps = 30;
  /// Smallest search radius (m) around a lost target's last sighting.
  static constexpr double kMinSearchRadius = 5.0;

  /// @param field the predictions are clamped into it.
  TargetTracker(RobotId self, const FieldSpec& field) : self_(self), field_(field) {}

  /// Gains of an alpha-beta filter over each target this robot senses on consecutive
  /// steps (m, swarm frame, one step the time unit): with noisy readings, position and
  /// velocity are smoothed instead of read from the last two sightings, whose difference
  /// carries sqrt(2) times the reading's noise into every step of a ring robot.
  /// @throws std::invalid_argument unless 0 < alpha <= 1 and 0 <= beta <= 2 (stable)
  void smooth(double alpha, double beta);
  bool smoothed() const { return alpha_ > 0.0; }

  /// The readings of step `step` at the robot's position `own` (m, swarm frame): targets
  /// detected (within R) and target bodies (proximity range, collision avoidance only).
  /// A target new to this robot is queued for take_reports() and makes it a leader.
  void observe(Step step, const Vec2& own, const std::vector<TargetOffset>& detected,
               const std::vector<TargetOffset>& bodies);

  /// Adds a target report (own or a peer's). Every agent keeps the earliest sighting
  /// (ties: the lowest reporter id). @returns true if the target was unknown.
  bool merge_report(const TargetReport& report);
  /// Keeps a shared sighting if it is of one of the target's two latest steps (per step:
  /// the lowest reporter id), so the set is the same whatever order deltas come in.
  void merge_sighting(const TargetReport& sighting);
  /// Moves the own sightings since the last delta into `delta` (per target the first and
  /// the latest) and merges them here too, as the peers will.
  void add_own_sightings(CoverageDelta& delta);
  /// Targets first seen by this robot since the last call.
  std::vector<TargetReport> take_reports();

  const std::map<int, TargetReport>& known() const { return known_; }
  /// This robot has seen a target itself (the paper: it reports it and leads).
  bool leading() const { return leading_; }
  /// Per target the shared sightings of its two latest steps.
  const std::map<int, std::map<Step, TargetReport>>& shared() const { return shared_; }
  /// The latest shared sighting of `target`. @throws std::out_of_range if it has none.
  const TargetReport& last_shared(int target) const { return shared_.at(target).rbegin()->second; }
  /// Where this robot senses `target` now (m, swarm frame), if it does.
  std::optional<Vec2> seen_now(int target) const;
  /// Target bodies of the last readings, with their velocity where they were also sensed
  /// at the step before.
  const std::vector<MovingBody>& bodies() const { return bodies_; }

  /// Velocity (m per step) from the two latest shared sightings of `target`, or zero.
  Vec2 shared_velocity(int target) const;
  /// Velocity (m per step) of `target`: from this robot's own sightings (detections,
  /// else target bodies) of the last two steps if it has them, else from the shared
  /// sightings, else zero. Robots on one ring then move in the same frame, which their
  /// half-gap clearance needs.
  Vec2 velocity(int target) const;
  /// The latest shared position of `target` extrapolated to `step` at its shared
  /// velocity, at most kMaxPredictionSteps ahead, clamped into the field.
  /// @throws std::out_of_range if the target has no shared sighting.
  Vec2 predicted(int target, Step step) const;

  /// For a robot that traps `target` and does not sense it at step `now`: once nobody
  /// has reported it for kLostAfterSteps and the robot at `own` came within `arrived`
  /// (m) of where it was predicted (`predicted`), or while it searches since the same
  /// last sighting, where to search (the search lasts until a newer sighting).
  std::optional<LostTargetSearch> search_if_lost(int target, Step now, const Vec2& own, const Vec2& predicted,
                                                 double arrived);

 private:
  RobotId self_;
  FieldSpec field_;
  std::map<int, TargetReport> known_;
  std::vector<TargetReport> pending_reports_;
  bool leading_ = false;
  std::map<int, std::map<Step, TargetReport>> shared_;
  /// Own sightings since the last delta: the first and the latest per target.
  std::map<int, std::pair<TargetReport, TargetReport>> unsent_;
  /// Targets sensed now and at the previous step (m, swarm frame), and the velocity of
  /// those sensed at both.
  std::map<int, Vec2> seen_now_;
  std::map<int, Vec2> seen_before_;
  std::map<int, Vec2> own_velocity_;
  std::map<int, Vec2> velocity_before_;
  /// The alpha-beta filter's gains; alpha 0: off.
  double alpha_ = 0.0;
  double beta_ = 0.0;
  /// Target bodies by id at this and at the previous step (m, swarm frame).
  std::map<int, Vec2> bodies_now_;
  std::map<int, Vec2> bodies_before_;
  std::vector<MovingBody> bodies_;
  /// Per target: the step of the sighting after which this robot began to search for it.
  std::map<int, Step> searching_since_;
};

}  // namespace swarm
