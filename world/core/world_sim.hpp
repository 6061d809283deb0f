#pragma once
/// The simulator's ground truth: robots (holonomic, speed-limited, with bodies), targets,
/// sensing and every metric of SPEC.md. One call of advance() is one world step.
#include <optional>
#include <set>
#include <utility>
#include <vector>

#include "common/disk_sweep.hpp"
#include "common/grid.hpp"
#include "common/messages.hpp"
#include "common/mission.hpp"
#include "common/rng.hpp"
#include "common/summary.hpp"
#include "world/core/coverage_metrics.hpp"

namespace swarm {

struct RobotTruth {
  RobotId id = 0;
  Pose2 pose;
  bool alive = true;
};

/// Start positions of the mission's robots: the scenario's list, or uniform random from
/// the world stream of the seed.
/// @throws std::invalid_argument if a listed position lies outside the field.
std::vector<Vec2> initial_positions(const MissionConfig& mission);

class WorldSim {
 public:
  /// Places the robots (step 0) and counts their initial coverage.
  explicit WorldSim(const MissionConfig& mission);

  Step step() const { return step_; }
  const Grid& grid() const { return grid_; }
  const MissionConfig& mission() const { return mission_; }
  const std::vector<RobotTruth>& robots() const { return robots_; }
  std::vector<RobotId> live_robots() const;
  /// What robot `id` senses now.
  SensingFrame sense(RobotId id) const;

  /// Integrates one step. commands[i] is robot i's command; an empty one (silent robot)
  /// holds still and is counted. Non-finite commands hold still and are counted too.
  void advance(const std::vector<std::optional<VelocityCommand>>& commands);

  /// True when the run is over (full coverage if the scenario stops there, or max steps).
  bool done() const;
  const CoverageMetrics& coverage() const { return metrics_; }
  /// The summary of the run so far (wall-clock fields left at zero).
  RunSummary summary() const;

 private:
  void update_contacts();
  void update_detections();

  MissionConfig mission_;
  Grid grid_;
  std::vector<RobotTruth> robots_;
  std::vector<DiskSweep> sweeps_;
  CoverageMetrics metrics_;
  Step step_ = 0;
  std::set<std::pair<RobotId, RobotId>> contacts_;
  int collisions_ = 0;
  std::int64_t silent_robot_steps_ = 0;
  std::int64_t rejected_commands_ = 0;
  std::vector<TargetDetection> detections_;
};

}  // namespace swarm
