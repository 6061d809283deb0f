#pragma once
/// The simulator's ground truth: robots (holonomic, speed-limited, with bodies), targets,
/// sensing and every metric of docs/spec.md. One call of advance() is one world step.
#include <optional>
#include <set>
#include <utility>
#include <vector>

#include "common/disk_sweep.hpp"
#include "common/grid.hpp"
#include "common/messages.hpp"
#include "common/mission.hpp"
#include "common/obstacle_geometry.hpp"
#include "common/rng.hpp"
#include "common/summary.hpp"
#include "world/core/relative_sensing.hpp"
#include "world/core/area_sensing.hpp"
#include "world/core/coverage_metrics.hpp"

namespace swarm {

/// Where a moving thing (a target, an obstacle's reference point) is and how it goes on.
struct MovingState {
  Vec2 position{0.0, 0.0};
  /// Current velocity (m per step) of a constant-velocity motion (flips at the edges).
  Vec2 velocity{0.0, 0.0};
  /// Index of the next waypoint (waypoint motions).
  std::size_t next_waypoint = 0;
};

/// One step of `motion` (MotionSpec) from `start`: at constant velocity, reflected where
/// the reference point comes within `margin` (m, per axis) of the field's edges, or
/// `speed` further along the waypoint loop.
void move_along(MovingState& m, const MotionSpec& motion, const Vec2& start, const FieldSpec& field,
                const Vec2& margin);

/// A target's true state.
struct TargetTruth {
  int id = 0;
  MovingState motion;
  const Vec2& position() const { return motion.position; }
};

/// Trapping measures of every target (by id) from true positions (TargetTrap: robots =
/// the target's quota; the ratio and the uniformity over its quota nearest robots).
std::vector<TargetTrap> measure_traps(const std::vector<Vec2>& live_robots, const std::vector<TargetTruth>& targets,
                                       double ring_radius, double tolerance);

/// An obstacle's true state: its shape at the start and where its reference point is.
struct ObstacleTruth {
  int id = 0;
  Shape start;
  MovingState motion;
  /// The shape now: the start shape moved with its reference point.
  Shape shape() const { return start.translated(motion.position - start.centre); }
};

/// The shape of an obstacle of the scenario at the start.
/// @throws std::invalid_argument on bad geometry (the loader rejects it first)
Shape shape_of(const ObstacleSpec& spec);

struct RobotTruth {
  RobotId id = 0;
  Pose2 pose;
  bool alive = true;
  /// Hardware failures (FailureSpec kMotors, kBlind): it no longer moves / senses.
  bool motors = true;
  bool sensor = true;
};

/// Start positions of the mission's robots: the scenario's list, or uniform random from
/// the world stream of the seed.
/// @throws std::invalid_argument if a listed position lies outside the field.
std::vector<Vec2> initial_positions(const MissionConfig& mission);

class WorldSim {
 public:
  /// Places the robots (step 0) and counts their initial coverage.
  explicit WorldSim(const MissionConfig& mission);
  /// Its parts hold pointers into it (the robots' sweeps into the grid).
  WorldSim(const WorldSim&) = delete;
  WorldSim& operator=(const WorldSim&) = delete;
  WorldSim(WorldSim&&) = delete;
  WorldSim& operator=(WorldSim&&) = delete;

  Step step() const { return step_; }
  const Grid& grid() const { return grid_; }
  const MissionConfig& mission() const { return mission_; }
  const std::vector<RobotTruth>& robots() const { return robots_; }
  const std::vector<ObstacleTruth>& obstacles() const { return obstacles_; }
  const std::vector<TargetTruth>& targets() const { return targets_; }
  std::vector<RobotId> live_robots() const;
  /// Start positions (m), by robot id.
  const std::vector<Vec2>& starts() const { return starts_; }
  /// The partition the robots search by: the owner of every grid cell (Voronoi cell of
  /// the start positions, dead robots' cells handed over if the mission says so).
  const std::vector<RobotId>& cell_owners() const { return owner_; }
  /// Failures so far, in order.
  const std::vector<RobotFailure>& failures() const { return failures_; }
  /// First detections of targets so far, in order.
  const std::vector<TargetDetection>& detections() const { return detections_; }
  /// Pairs in contact during the last step: robot-robot (lower id first) and robot-target
  /// at their closest approach within the step, robot-obstacle at its end (the world stops
  /// a robot where its body first touches an obstacle).
  const std::set<std::pair<RobotId, RobotId>>& robot_contacts() const { return contacts_; }
  const std::set<std::pair<RobotId, int>>& target_contacts() const { return target_contacts_; }
  const std::set<std::pair<RobotId, int>>& obstacle_contacts() const { return obstacle_contacts_; }
  /// What robot `id` senses now.
  SensingFrame sense(RobotId id) const;

  /// Integrates one step. commands[i] is robot i's command; an empty one (silent robot)
  /// holds still and is counted. Non-finite commands hold still and are counted too.
  void advance(const std::vector<std::optional<VelocityCommand>>& commands);

  /// Robot `id`, declared lost, asked to come back: it is back from step `back` (after
  /// the current one). No effect on a live robot or one already due back.
  void schedule_return(RobotId id, Step back);
  /// The dead robots due back at step `back` (scheduled returns, MissionConfig::rejoins,
  /// and those of schedule_return).
  std::vector<RobotId> returning_at(Step back) const;

  /// The drivers compare the live agents' replica digests at each exchange step (after
  /// the exchange every replica holds the same counters, unless deltas were lost): one
  /// check, and whether they agreed. Counted in the summary.
  void record_replica_check(bool agree);

  /// Robot `id` is gone without a schedule (its process vanished): dead from the next
  /// step on, recorded as a failure of kind "lost". No effect on a robot already dead.
  void declare_lost(RobotId id);

  /// True when the run is over (full coverage if the scenario stops there, or max steps).
  bool done() const;
  const CoverageMetrics& coverage() const { return metrics_; }
  const AreaSensing& area_sensing() const { return area_; }
  /// The summary of the run so far (wall-clock fields left at zero).
  RunSummary summary() const;

 private:
  void update_contacts();
  void move_obstacles();
  /// The end of a robot's step from -> to, cut where its body would first touch an
  /// obstacle (obstacles stop robots; a robot already touching one may only move away).
  Vec2 stop_at_obstacles(const Vec2& from, const Vec2& to) const;
  void update_detections();
  void move_targets();
  /// Smallest distance (m) between robot i and target k during the last step (both
  /// moving linearly), or now at step 0: "came within R" for sensing and detection.
  double closest_approach(std::size_t robot, std::size_t target) const;
  /// Smallest distance (m) between robots a and b during the last step, or now at step 0.
  double closest_robot_approach(std::size_t a, std::size_t b) const;
  void update_traps();
  /// Drops the robots whose scheduled failure is at the current step.
  void apply_failures();
  /// Takes back the robots whose scheduled return (MissionConfig::rejoins) is now.
  void apply_restarts();
  /// Free cells of `robot`'s Voronoi cell still uncovered: the partition the agents
  /// search by (owner_).
  std::vector<CellIndex> uncovered_cells_of(RobotId robot) const;
  /// Records takeover_steps of the failures whose cells are all covered now.
  void update_takeovers();

  MissionConfig mission_;
  Grid grid_;
  std::vector<RobotTruth> robots_;
  std::vector<Vec2> starts_;
  /// The Voronoi owner of every grid cell: the robot whose start is nearest (ties: the
  /// lower id); with repartition_on_failure a dead robot's cells go to the live robot
  /// with the nearest start, as the agents do.
  std::vector<RobotId> owner_;
  /// Per entry of failures_: its cells not yet covered again (uncovered_cells_of).
  std::vector<std::vector<CellIndex>> takeover_left_;
  std::vector<DiskSweep> sweeps_;
  CoverageMetrics metrics_;
  /// Area within R of the robots' paths, and its share at full coverage.
  AreaSensing area_;
  std::optional<double> area_sensed_at_full_pct_;
  Step step_ = 0;
  std::set<std::pair<RobotId, RobotId>> contacts_;
  int robot_collisions_ = 0;
  int target_collisions_ = 0;
  int obstacle_collisions_ = 0;
  /// Smallest gap (m) seen between a robot's body and an obstacle, at the end of a step.
  std::optional<double> min_obstacle_clearance_;
  std::int64_t silent_robot_steps_ = 0;
  std::int64_t rejected_commands_ = 0;
  std::vector<TargetDetection> detections_;
  std::vector<TargetTruth> targets_;
  /// Positions at the start of the last step (robots, targets), for closest approaches.
  std::vector<Vec2> robots_before_;
  std::vector<Vec2> targets_before_;
  std::set<std::pair<RobotId, int>> target_contacts_;
  std::vector<ObstacleTruth> obstacles_;
  /// The obstacles' shapes now (kept with obstacles_).
  std::vector<Shape> obstacle_shapes_;
  std::set<std::pair<RobotId, int>> obstacle_contacts_;
  /// Trapping: the latest measures, the first trapped step, the current run of trapped steps.
  std::vector<TargetTrap> traps_;
  std::optional<Step> time_to_trap_;
  int trapped_run_ = 0;
  std::vector<RobotFailure> failures_;
  std::map<int, std::int64_t> rejoins_;
  /// Returns of lost robots (schedule_return), with the scheduled ones of the mission.
  std::vector<std::pair<RobotId, Step>> returns_;
  std::int64_t replica_checks_ = 0;
  std::int64_t replica_splits_ = 0;
  /// localization { mode: RELATIVE }: the robots' own-frame odometry, noisy ranging and
  /// the agents' pose errors.
  std::optional<RelativeSensing> relative_;
};

}  // namespace swarm
