#pragma once
/// Plain-struct forms of what flows between the world and the agents (the DDS nodes
/// convert IDL samples to and from these; the in-process driver passes them directly).
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "common/types.hpp"

namespace swarm {

/// One relative measurement, in the measuring robot's frame.
struct RangeBearing {
  int id = 0;
  /// Distance (m) between centres.
  double range = 0.0;
  /// Angle (rad) from the robot's heading, counter-clockwise, in (-pi, pi].
  double bearing = 0.0;
};

/// One proximity ray that hit an obstacle, in the measuring robot's frame.
struct ObstacleReading {
  /// Ray angle (rad) from the robot's heading, counter-clockwise, in (-pi, pi].
  double bearing = 0.0;
  /// Distance (m) from the robot's centre to the obstacle's boundary along the ray.
  double range = 0.0;
};

/// What robot `robot` senses at the end of step `step`.
struct SensingFrame {
  RobotId robot = 0;
  Step step = 0;
  /// Odometry pose: in the mission frame with localization { mode: MISSION }, in the
  /// robot's own start frame (drifting) with RELATIVE.
  Pose2 odometry;
  /// Every other live robot within the proximity range (MissionConfig::proximity_range(),
  /// at least R): the robot's collision-avoidance sensor. Those within R are the
  /// neighbours of the paper's Eqs. 3-4.
  std::vector<RangeBearing> neighbours;
  /// Targets detected: within R at some point of the step (measured at its end).
  std::vector<RangeBearing> targets;
  /// Every target body within the proximity range at the end of the step, for collision
  /// avoidance only: the id serves to track a body between steps, a target counts as
  /// detected only through `targets`.
  std::vector<RangeBearing> target_bodies;
  /// The rays of the robot's proximity ring that hit an obstacle within their reach.
  std::vector<ObstacleReading> obstacles;
  /// localization { mode: RELATIVE }: every other live robot within the ranging range
  /// (MissionConfig::ranging_range), and the markers within it (id: the marker's index in
  /// MissionConfig::markers()). Empty in MISSION mode.
  std::vector<RangeBearing> ranged_robots;
  std::vector<RangeBearing> markers;
  /// Wall clock: the step of this robot's command it moved by in the period before this
  /// frame (0: none; held still). The commands the agent sent after it are still on
  /// their way, and the agent plans from where they will take the robot.
  Step applied_command_step = 0;
};

/// What an agent announces about itself.
struct PeerState {
  RobotId robot = 0;
  Step step = 0;
  /// Pose in the swarm's shared frame (m, rad).
  Pose2 pose;
  AgentMode mode = AgentMode::kSearching;
  /// localization { mode: RELATIVE }, at step 0: what the robot ranged (SensingFrame's
  /// ranged_robots and markers, in its own frame), from which the swarm agrees on its frame.
  std::vector<RangeBearing> survey_robots = {};
  std::vector<RangeBearing> survey_markers = {};
};

/// A target seen by an agent (shared on the targets topic; every agent keeps the same list).
struct TargetReport {
  int target = 0;
  RobotId reporter = 0;
  /// Step of the sighting.
  Step step = 0;
  /// Estimated target position (m, swarm frame).
  Vec2 position{0.0, 0.0};
};

/// Absolute visit counters of one robot for the cells that changed since its last delta.
struct CoverageDelta {
  RobotId robot = 0;
  Step step = 0;
  /// Sender's position (m, swarm frame) at `step`, for work sharing.
  Vec2 position{0.0, 0.0};
  /// (cell, number of visits by `robot` so far), cells strictly increasing.
  std::vector<std::pair<CellIndex, std::uint16_t>> counts;
  /// Targets the sender senses at `step` (reporter = robot), so that every agent holds
  /// the same, fresh target positions after each exchange (moving targets, Algorithm 2).
  std::vector<TargetReport> sightings;
  /// The sender's obstacle hits at `step` (ObstacleMap::Key raster points, increasing):
  /// all of them, replacing those of an earlier delta.
  std::vector<std::int64_t> hits;
  /// The sender found its motors failed (it was commanded to move and did not, for
  /// several steps): it holds still from now on, and its cells go to the others.
  bool disabled = false;
  /// localization { mode: RELATIVE }: the standard deviation (m) the sender gives its
  /// position; peers that range it correct their own by it. 0 in MISSION mode.
  double position_sigma = 0.0;
};

/// What one agent's replica holds about one robot, in a ReplicaSnapshot.
struct RobotReplica {
  /// The robot's visit counters (absolute), cells strictly increasing.
  std::vector<std::pair<CellIndex, std::uint16_t>> counts;
  /// Its last exchanged position (m, swarm frame) and that delta's step; none: unknown
  /// (dead, or not heard from yet).
  std::optional<Vec2> position;
  Step position_step = 0;
  /// Its obstacle hits (ObstacleMap keys, increasing) and the step of the delta that
  /// brought them.
  std::vector<std::int64_t> hits;
  Step hits_step = 0;
  /// Out of the search (dead or disabled); dead since `dead_since` (none: alive).
  bool retired = false;
  std::optional<Step> dead_since;
  /// Earlier deaths it came back from: [dead from, back from) steps, oldest first.
  std::vector<std::pair<Step, Step>> past_deaths;
  /// Uncovered grid cells of its Voronoi cell and the sum of their centres (m).
  int remaining = 0;
  Vec2 uncovered_sum{0.0, 0.0};
  /// The work-sharing assignment (owner of the cell it works in, -1: none) and the
  /// trapping assignment (target id, -1: none) of the last exchange.
  int works_in = -1;
  int target_of = -1;
};

/// The swarm's shared state as one agent holds it after an exchange step: what every
/// live agent agrees on then. A restarted agent takes it from a peer and carries on
/// (issue #5, "snapshot on rejoin").
struct ReplicaSnapshot {
  /// Whose replica, for which rejoining robot, after which exchange step.
  RobotId sender = 0;
  RobotId joiner = 0;
  Step step = 0;
  /// One entry per robot of the mission, by id.
  std::vector<RobotReplica> robots;
  /// Voronoi owner of every grid cell (after hand-overs), and the robots' start positions.
  std::vector<RobotId> owner;
  std::vector<Vec2> sites;
  /// Cells the shared obstacle map holds blocked, increasing.
  std::vector<CellIndex> blocked;
  /// Every known target (earliest sighting) and the shared sightings of the two latest
  /// steps per target.
  std::vector<TargetReport> known_targets;
  std::vector<TargetReport> sightings;
  bool trapping = false;
};

}  // namespace swarm
