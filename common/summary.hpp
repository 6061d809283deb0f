#pragma once
/// The summary of one run, with the metric names of docs/spec.md.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace swarm {

struct TargetDetection {
  int target_id = 0;
  /// First step at whose end a robot was within R of the target.
  std::int64_t step = -1;
  int robot_id = -1;
};

/// Trapping measures of one target at the end of a run (docs/spec.md).
struct TargetTrap {
  int target_id = 0;
  /// Robots the target should get: floor(n / nr), plus one for the lowest ids.
  int robots = 0;
  /// Robots within the ring tolerance of R_s.
  int on_ring = 0;
  double ring_radius_ratio = 0.0;
  double angular_uniformity = 0.0;
};

/// A robot that failed during the run (scheduled failure).
struct RobotFailure {
  int robot = 0;
  std::int64_t step = 0;
  /// "kill", "stop", "motors", "blind" or "lost" (FailureSpec::Kind).
  std::string kind = "kill";
  /// Trapping: the lowest angular_uniformity over the targets just before the failure.
  std::optional<double> uniformity_before;
  /// Trapping: steps from the failure until every target again had its (new) quota on
  /// the ring with angular_uniformity >= 0.9; empty if that never happened.
  std::optional<std::int64_t> respace_steps;
  /// Search: free cells of the robot's Voronoi cell (among the start positions, the
  /// partition the agents search by) still uncovered at the failure.
  int cells_left = 0;
  /// Search: takeover_steps of docs/spec.md, steps from the failure until every one of those
  /// cells is covered; empty if that never happened.
  std::optional<std::int64_t> takeover_steps;
};

/// localization { mode: RELATIVE }: the agents' pose estimates against the truth
/// (position error: m, centre to centre; heading: deg).
struct PoseErrorSummary {
  /// Step 0: the frame the swarm agreed on.
  double start_p50_m = 0.0;
  double start_max_m = 0.0;
  double start_heading_max_deg = 0.0;
  /// Robots within the ranging range of a robot at the start, mean over the robots.
  double start_ranged_mean = 0.0;
  /// Every robot-step after step 0 (live robots).
  double run_p50_m = 0.0;
  double run_p95_m = 0.0;
  double run_max_m = 0.0;
  double run_heading_p95_deg = 0.0;
  std::int64_t samples = 0;
};

struct RunSummary {
  std::string scenario;
  std::string controller;
  int robots = 0;
  std::uint64_t seed = 0;
  int free_cells = 0;
  int covered_cells = 0;
  double coverage_pct = 0.0;
  /// First step at whose end every free cell had a visit; empty if never.
  std::optional<std::int64_t> steps_to_full_coverage;
  double recovered_rate_pct = 0.0;
  double redundancy = 0.0;
  /// Share (%) of the field's area that lay within R of a robot's path when the field was
  /// fully covered (at the end if it never was): the cell-centre metrics above can be met
  /// while parts of the area stay unsensed (world/core/area_sensing.hpp).
  double area_sensed_pct = 0.0;
  int one_cell_per_step_ref = 0;
  /// one_cell_per_step_ref / steps_to_full_coverage; empty without full coverage.
  std::optional<double> efficiency;
  std::vector<TargetDetection> targets_detected;
  /// Robot-robot, robot-target and robot-obstacle contacts, each counted when it begins
  /// (the sum of the three counts below).
  int collisions = 0;
  int robot_collisions = 0;
  int target_collisions = 0;
  int obstacle_collisions = 0;
  /// Smallest gap (m) between a robot's body and an obstacle at the end of any step
  /// (negative: overlap); empty without obstacles.
  std::optional<double> min_obstacle_clearance;
  /// First step at whose end every target had its robots on the ring; empty if never.
  std::optional<std::int64_t> time_to_trap;
  /// Per target, at the end (trapping scenarios only).
  std::vector<TargetTrap> traps;
  std::vector<RobotFailure> failures;
  /// Restarted robots (RestartSpec): robot -> the step from which it was back.
  std::map<int, std::int64_t> rejoins;
  /// Exchange steps at which the live agents' replica digests were compared, and of them
  /// those where they differed (lost deltas, a partition): 0 in a healthy run.
  std::int64_t replica_checks = 0;
  std::int64_t replica_splits = 0;
  /// The agents' pose errors; empty with localization { mode: MISSION } (none there).
  std::optional<PoseErrorSummary> pose_error;
  /// Steps the world ran.
  std::int64_t steps = 0;
  /// Robot-steps in which a live robot sent no command in time and held still.
  std::int64_t silent_robot_steps = 0;
  /// Robots alive at the end.
  int live_robots = 0;
  bool full_coverage = false;
  /// Samples or commands from the network rejected by validation (dropped, counted).
  std::int64_t rejected_samples = 0;
  /// Which driver ran the mission: "inproc" or "lockstep-dds" (not a metric).
  std::string driver;
  /// With DDS: how the processes found each other (idl/dds/dds_setup.hpp: "loopback",
  /// "lan (address ..., N peers)", "discovery-server (...)"); empty in process.
  std::string discovery;
  double wall_s = 0.0;
  double steps_per_s = 0.0;
  /// Multi-process runs (wall time, not a metric of the mission): robot -> when the
  /// world saw its agent's liveliness lease expire, on the steady clock all processes of
  /// the host share (s since its epoch).
  std::map<int, double> liveliness_lost_at_s;
  /// Robot -> seconds from the launcher's SIGKILL of its agent to that lease expiring.
  std::map<int, double> detection_latency_s;
};

/// JSON text of a summary (keys of docs/spec.md; not-applicable metrics are null).
std::string to_json(const RunSummary& s, int indent = 2);
/// With --progress-lines, swarm_world and swarm_observe end their stdout with this and
/// the summary's JSON on one line (to_json(s, -1)): the launcher reads it from any host.
inline constexpr const char* kSummaryLinePrefix = "summary ";
/// Reads a summary written by to_json.
/// @throws std::runtime_error naming the first missing or mistyped key.
RunSummary summary_from_json(const std::string& text);
/// Short human table of the main metrics, one "name  value" line each.
std::string to_table(const RunSummary& s);

}  // namespace swarm
