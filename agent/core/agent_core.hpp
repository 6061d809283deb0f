#pragma once
/// One robot's algorithm, independent of middleware: the DDS node and the in-process
/// driver both call it in the same order, so they compute the same run.
///
/// Per step k: observe(sensing k); if exchange_due(k): take_delta(k), publish it, merge
/// every live peer's delta of step k; then decide() and send the command.
/// Step 0 additionally exchanges initial states: start() before, partition() after.
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "agent/core/controller.hpp"
#include "agent/core/coverage_replica.hpp"
#include "agent/core/localization.hpp"
#include "agent/core/trapping.hpp"
#include "agent/core/voronoi.hpp"
#include "agent/core/work_sharing.hpp"
#include "agent/core/lanes.hpp"
#include "agent/core/obstacle_map.hpp"
#include "common/grid.hpp"
#include "common/messages.hpp"
#include "common/mission.hpp"
#include "common/rng.hpp"

namespace swarm {

class AgentCore {
 public:
  /// @throws std::invalid_argument for a bad robot id or an unknown controller.
  AgentCore(const MissionConfig& mission, RobotId self);

  RobotId id() const { return self_; }
  /// Ingests the sensing of one step: own pose, own coverage along the odometry path.
  /// @throws std::invalid_argument if the frame is for another robot or out of order.
  void observe(const SensingFrame& sensing);
  /// The state to announce for the last observed step.
  PeerState state() const;
  /// Builds the Voronoi partition from every robot's initial state (own included).
  /// @throws std::invalid_argument if a robot's state is missing or outside the field.
  void partition(const std::vector<PeerState>& initial_states);
  /// True if step k is an exchange step (coverage deltas go out and come in).
  bool exchange_due(Step k) const { return k % static_cast<Step>(exchange_period_) == 0; }
  /// Own coverage counters raised since the last exchange (`full_state`: all of them, for
  /// peers that may have missed earlier deltas).
  CoverageDelta take_delta(bool full_state = false);
  /// Merges a peer's coverage delta. @returns counters raised.
  int merge(const CoverageDelta& delta);
  /// The robots the world holds alive at the last observed step (from its sensing): the
  /// missing ones are dropped from work sharing and trapping from now on; a dead robot
  /// listed again was restarted and is back (a new incarnation, without cells of its
  /// own when its cells went to the others).
  void set_live(const std::vector<RobotId>& live);
  /// If robot `j` was dead at step `step` (it is, or it was and came back since): the
  /// step its death began. A claim of `j` for such a step comes from an old incarnation.
  std::optional<Step> dead_at(RobotId j, Step step) const;
  /// The shared state as this agent holds it now (call after decide() at an exchange
  /// step), for robot `joiner` to carry on from.
  /// @throws std::logic_error before partition().
  ReplicaSnapshot snapshot(RobotId joiner) const;
  /// Takes over a peer's snapshot: this agent is a restarted robot, created fresh and not
  /// yet fed any frame. It then observes the frame of the step after the snapshot's.
  /// @throws std::invalid_argument if the snapshot is for another robot or does not fit
  ///         the mission (sizes, ids, cells, keys), std::logic_error if this agent has run.
  void restore(const ReplicaSnapshot& snapshot);
  /// Decides the command for the last observed step.
  ControllerOutput decide();

  /// Targets first seen by this robot since the last call (to publish on `targets`).
  std::vector<TargetReport> take_target_reports();
  /// Adds a peer's target report. @returns true if the target was unknown.
  bool merge_target(const TargetReport& report);
  const std::map<int, TargetReport>& known_targets() const { return known_targets_; }
  /// Target this robot traps (-1: none, or not trapping).
  int trap_target() const;

  /// Searching; leading once it has seen a target itself (paper: it reports it and
  /// leads); finished when its replica holds the whole field covered.
  AgentMode mode() const;
  bool partitioned() const { return !own_cell_.empty(); }
  const CoverageReplica& coverage() const { return coverage_; }
  /// Cells the obstacle map, from the hits of all robots as of the last exchange, holds
  /// inside an obstacle: they need no visit. 1 per blocked cell.
  const std::vector<std::uint8_t>& blocked() const { return blocked_; }
  /// Every cell is covered or blocked.
  bool field_done() const { return coverage_.covered_cells() + blocked_uncovered_ == coverage_.cell_count(); }
  const VoronoiCell& voronoi_cell() const { return cell_polygon_; }
  int own_uncovered() const { return own_uncovered_; }
  /// Owner id of the cell this robot works in now (itself, a robot it helps, or -1).
  int works_in() const { return works_in_; }

 private:
  void record_visits(const std::vector<CellIndex>& cells);
  /// A cell needs no visit any more (covered, or blocked): the work counts go down.
  void count_newly_covered(CellIndex cell);
  /// A cell got its first visit: the work counts go down unless it was blocked already.
  void note_covered(CellIndex cell);
  /// The reverse: a cell no longer blocked and not covered needs a visit again.
  void count_newly_open(CellIndex cell);
  bool done(CellIndex cell) const { return coverage_.covered(cell) || blocked_[cell] != 0; }
  /// Uncovered cells per Voronoi cell and in the own cell, from the replica and the claims.
  void count_work();
  /// Makes `cells` (increasing) the blocked cells, adjusting the work counts.
  void set_blocked(const std::vector<CellIndex>& cells);
  /// Recomputes the work-sharing assignment (at exchange steps, when replicas agree).
  void rebalance();
  /// Keeps the sightings of a target's two latest steps (per step: lowest reporter id).
  void merge_sighting(const TargetReport& sighting);
  /// Enters trapping when the scenario's condition holds; reassigns at exchange steps.
  void update_trapping(bool exchange_step);
  /// Algorithm 2's assignment from the shared robot and target positions.
  void reassign_targets();
  /// Velocity (m per step) from the two latest shared sightings of a target, or zero.
  Vec2 shared_velocity(int target) const;
  std::optional<TrapGoal> trap_goal();
  /// The mission expects more targets than the swarm knows (trapping.expected_targets).
  bool targets_missing() const;
  /// Shared position of a target extrapolated to `step` at the velocity of its last two
  /// shared sightings (constant-velocity model; the last position if there is one).
  Vec2 predicted_target(int target, Step step) const;
  /// Velocity (m per step) of a target: from this robot's own sightings (detections, else
  /// target bodies within the proximity range) of the last two steps if it has them, else
  /// from the two latest shared sightings, else zero. Robots on one ring then move in the
  /// same frame, which their half-gap clearance needs.
  Vec2 target_velocity(int target) const;
  void set_work_area(int owner);
  /// Target bodies of the last sensing, with their velocity where they were also sensed
  /// at the step before (collision avoidance only).
  void track_target_bodies();

  MissionConfig mission_;
  RobotId self_;
  Grid grid_;
  int exchange_period_;
  std::unique_ptr<Controller> controller_;
  std::unique_ptr<Localization> localization_;
  RandomStream rng_;
  /// Per target: the step of the sighting after which this robot began to search for it
  /// (it was lost); it searches until a newer sighting arrives.
  std::map<int, Step> searching_since_;
  Lanes lanes_;
  /// The robot's own visits (on lane lines only, with lanes).
  LaneSweep sweep_;
  CoverageReplica coverage_;
  /// Learned from this robot's obstacle readings and its peers' hits (from their deltas,
  /// the latest by step per peer in peer_hit_steps_); rebuilt at exchange steps, so every
  /// agent holds the same blocked cells when it shares work.
  ObstacleMap obstacle_map_;
  std::vector<Step> peer_hit_steps_;
  std::vector<CellIndex> blocked_cells_;
  std::vector<std::uint8_t> blocked_;
  /// The robot has had an obstacle reading (so it holds or held hits of its own).
  bool own_hits_ = false;
  /// Blocked cells not covered (they count as done).
  int blocked_uncovered_ = 0;
  std::optional<SensingFrame> last_;
  Pose2 pose_;
  std::vector<std::uint8_t> own_cell_;
  VoronoiCell cell_polygon_;
  int own_uncovered_ = 0;
  std::vector<CellIndex> newly_covered_;
  std::map<int, TargetReport> known_targets_;
  std::vector<TargetReport> pending_reports_;
  bool leading_ = false;
  /// Voronoi owner of every grid cell (a dead robot's cells go to live robots when
  /// repartition_on_failure).
  std::vector<RobotId> owner_;
  /// The robots' start positions: the Voronoi sites.
  std::vector<Vec2> sites_;
  /// Hands the cells of the dead robot `dead` to the live robot with the nearest start.
  void repartition_cells_of(RobotId dead);
  /// Last known position of every robot (from its coverage deltas; own pose for self).
  std::vector<std::optional<Vec2>> positions_;
  std::vector<Step> position_steps_;
  /// Robots the world declared dead, and how many.
  std::vector<bool> dead_;
  std::vector<std::optional<Step>> dead_since_;
  /// Per robot: earlier deaths it came back from, [dead from, back from) steps.
  std::vector<std::vector<std::pair<Step, Step>>> past_deaths_;
  /// The step of the snapshot this agent was restored from.
  Step restored_step_ = 0;
  /// Robot `j`, dead, is back (restarted) from the last observed step.
  void revive(RobotId j);
  std::size_t dead_count_ = 0;
  /// Robots out of the search: dead, or disabled (their motors failed). Their cells went
  /// to the others (repartition_on_failure) and they are no helpers.
  std::vector<bool> retired_;
  /// Takes robot `j` out of the search, as every agent does at this same step.
  void retire(RobotId j);
  /// This robot's motors failed: it was commanded to move and did not for
  /// kMotorFailureSteps steps in a row. It holds still and says so in its deltas.
  bool disabled_ = false;
  int motionless_steps_ = 0;
  /// Its sensor is blind: at kBlindAfterExchanges exchanges a peer well within the
  /// proximity range (by the peer's own delta of that step) was not among its readings.
  /// A blind robot holds still too (it could not keep clear of anything), disabled.
  void check_sensor();
  int unseen_peer_exchanges_ = 0;
  Vec2 last_command_{0.0, 0.0};
  /// Centre distances (m) kept from neighbours, targets and obstacle surfaces (bodies and a margin).
  double robot_clearance_ = 0.0;
  double target_clearance_ = 0.0;
  double obstacle_clearance_ = 0.0;
  /// The fastest target of the mission (m per step), for collision avoidance.
  double target_speed_limit_ = 0.0;
  double obstacle_speed_limit_ = 0.0;
  HelpAssignment assignment_;
  /// Uncovered cells per Voronoi cell (by owner) and the sum of their centres, kept
  /// up to date as cells get covered.
  std::vector<CellWork> cell_work_;
  std::vector<Vec2> uncovered_sum_;
  /// The cell worked in (owner id, -1: none) and its mask and uncovered count.
  int works_in_ = -1;
  std::vector<std::uint8_t> work_mask_;
  int work_uncovered_ = 0;
  /// The work area was split with other robots at the last exchange.
  bool shared_last_ = false;
  /// Trapping: target positions as every agent holds them after the last exchange, the
  /// targets this robot senses now, and the assignment of Algorithm 2.
  /// Per target the shared sightings of its two latest steps (lowest reporter per step):
  /// the same set whatever order the deltas are merged in.
  std::map<int, std::map<Step, TargetReport>> shared_targets_;
  /// Own sightings since the last delta: the first and the latest per target.
  std::map<int, std::pair<TargetReport, TargetReport>> unsent_sightings_;
  std::map<int, Vec2> seen_now_;
  /// Targets sensed at the previous step, and the velocity of those sensed at both.
  std::map<int, Vec2> seen_before_;
  std::map<int, Vec2> own_velocity_;
  /// Target bodies (collision avoidance): positions (m, swarm frame) by id at this and at
  /// the previous step, and the controller's view of them.
  std::map<int, Vec2> bodies_now_;
  std::map<int, Vec2> bodies_before_;
  std::vector<MovingBody> target_bodies_;
  bool trapping_ = false;
  TrapAssignment trap_assignment_;
  /// Mask of the whole Voronoi cell worked in (owner cell_mask_owner_).
  std::vector<std::uint8_t> cell_mask_;
  int cell_mask_owner_ = -2;
};

}  // namespace swarm
