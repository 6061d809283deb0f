#pragma once
/// The mission as the cores see it: a validated, plain-struct form of a scenario file.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/exit_codes.hpp"
#include "common/types.hpp"

namespace swarm {

/// Axis-aligned rectangular field [0, width] x [0, height] (m).
struct FieldSpec {
  double width = 300.0;
  double height = 300.0;
  /// `p` lies in the field (its boundary included).
  template <class Point>
  bool contains(const Point& p) const {
    return p.x() >= 0.0 && p.x() <= width && p.y() >= 0.0 && p.y() <= height;
  }
};

/// Parameters of the bacterial-chemotaxis controller (paper Eqs. 2-7, Algorithm 1).
struct BcParams {
  /// Coefficient a of the repulsion term a*D_i (Eq. 2), dimensionless.
  double a = 0.025;
  /// Coefficient b of the chemotaxis term (m per step); 0 means the robot's max speed.
  double b = 0.0;
  /// Standard deviation (rad) of the Gaussian turn distribution of Eq. 5 (mean 0).
  double turn_sigma_rad = 0.7;
  /// Largest angle (rad) between the current heading and a candidate that still counts
  /// as "moving straight" (Algorithm 1, line 5).
  double straight_tolerance_rad = 0.05;
  /// A step shorter than this fraction of the commanded one means "stuck" (line 6).
  double stuck_fraction = 0.2;
  /// Among equally near uncovered cells, prefer those with more covered neighbours, so
  /// the sweep hugs the covered frontier and leaves no islands (false = the paper's rule).
  bool frontier_bias = true;
  /// Once its own cell is covered, join the cell that would finish last (work_sharing.hpp)
  /// instead of the nearest uncovered cell (false = the paper's rule).
  bool share_work = true;
  /// With share_work: join a cell only if the work found there lasts at least this many
  /// times the trip (1: any gain). Larger values mean fewer, shorter trips over covered
  /// ground: fewer re-covered cells, a few more steps (work_sharing.hpp).
  double help_min_work_per_travel = 1.0;
  /// Sweep horizontal lanes 4L/3 apart (agent/core/lanes.hpp): the sensing strips of
  /// neighbouring lanes meet, so the whole area is sensed with 4/3 cells per step instead
  /// of one, and no cell centre is within R of two lane lines. false = the paper's rule:
  /// steer to cell centres.
  bool sweep_lanes = false;
  /// When a robot dies, its Voronoi cell's grid cells go to the live robot whose start
  /// is nearest, so they are searched at once as part of a live robot's own cell. false
  /// = the paper's way: they keep their high concentration and draw robots once those
  /// have covered their own.
  bool repartition_on_failure = true;
};

/// Parameters of the GRN entrapping baseline (agent/core/grn_controller.hpp).
struct GrnParams {
  /// Isoline of the morphogen that forms the pattern (0 < theta < 1).
  double theta = 0.5;
  /// Decay c, pattern gain b and neighbour gain r of the internal protein z. The default
  /// is the best time_to_trap of 15 settings tried on E9 (10 seeds); b = 0.4 already
  /// oscillates about the ring.
  double c = 0.3;
  double b = 0.3;
  double r = 0.02;
  /// Reach of the inter-robot term (m): robots nearer than this push. 0: the sensing
  /// range R. Of 0.5 m, R = 0.8 m, 1.2, 1.6 and 2.4 m tried on E9's tuning seeds 1..20,
  /// R gave the most even ring (uniformity 0.96, against 0.89 at 0.5 m and 0.46 from
  /// 1.6 m on, where robots across the ring push too), all with the same trap times
  /// within noise.
  double neighbour_range = 0.0;
};

/// Parameters of the artificial-potential-field baseline (agent/core/apf_controller.hpp).
struct ApfParams {
  /// Khatib's repulsive gains and ranges: a thing at distance rho < rho0 (m) pushes with
  /// gain (1/rho - 1/rho0) / rho^2 (gain in m^3), in units of the speed limit. A robot
  /// moves up to a cell per step, so the field reaches as far as the rays; the default
  /// gain balances the full attraction at rho = 0.3 m (with rho0 = 1.6 m), near enough to
  /// visit a cell beside an obstacle. The defaults are the best of about 25 settings on
  /// the tuning seeds of E4's trap and E8 (docs/baselines.md).
  double obstacle_gain = 0.033;
  /// 0: the proximity rays' reach, 2 R.
  double obstacle_range = 0.0;
  double robot_gain = 0.01;
  /// 0: the sensing range R.
  double robot_range = 0.0;
  /// A local minimum: in `stuck_steps` steps the distance to the goal shrank by less than
  /// `stuck_progress` times what the robot could have moved.
  int stuck_steps = 10;
  double stuck_progress = 0.1;
  /// The escape (Barraquand and Latombe's randomized potential field planner): a random
  /// run of this many steps, then down the potential again. 0: none (the pure APF, which
  /// stays in a local minimum: the paper's Fig. 9).
  int escape_steps = 10;
};

/// Parameters of the SACOdM search baseline (agent/core/sacodm_controller.hpp), its
/// colony's settings: the BC paper's (Sec. 4.5: 50 ants, evaporation 0.3, alpha 1,
/// beta 7); the number of iterations is ours (the paper does not give it).
struct AcoParams {
  int ants = 50;
  int iterations = 10;
  /// Weight of the pheromone (alpha) and of the distance heuristic (beta).
  double alpha = 1.0;
  double beta = 7.0;
  /// Share of the pheromone that evaporates after each iteration (rho).
  double evaporation = 0.3;
  /// Pheromone an ant that reached the goal lays on each cell of its path: Q / length (m).
  double deposit = 1.0;
};

/// Parameters of the MSAC search baseline (agent/core/msac_controller.hpp): the scouts'
/// settings (the BC paper gives none; ours).
struct ScoutParams {
  /// Scout ants per family.
  int ants = 10;
  /// Half side of the rolling window (cells): the window is the (2w+1)^2 cells about the
  /// robot, about what its proximity rays reach (2 R = 1.4 cells) and one more.
  int window = 3;
  /// Moves of each family before the search gives up.
  int max_rounds = 100;
};

/// Parameters of the RDPSO search baseline (agent/core/rdpso_controller.hpp).
struct RdpsoParams {
  /// Fractional coefficient of the velocity's memory (0 < alpha < 1; 0.6 as in the
  /// authors' FO-DPSO code).
  double alpha = 0.6;
  /// rho1..rho3: pulls toward the own best, the swarm's best, and away from obstacles.
  /// rho4, the pull that keeps a swarm's ad hoc network connected, is 0: communication
  /// here is global (the BC paper's assumption for all four algorithms). rho1, rho2 and
  /// stagnancy_max are the best of 16 settings tried on E8's tuning seeds 1..8 at M = 20
  /// and 40 (docs/baselines.md); the rest are the first guesses.
  double cognitive = 0.8;
  double social = 0.8;
  double obstacle = 0.8;
  /// Swarms at the start and robots in each (robots beyond them start excluded), and the
  /// least and most robots a swarm has.
  int swarms = 3;
  int initial_per_swarm = 3;
  int min_per_swarm = 2;
  int max_per_swarm = 5;
  /// Evaluations (exchange steps) without improvement after which a swarm is punished.
  int stagnancy_max = 3;
  /// Half side (cells) of the square about a position whose uncovered cells are its fitness.
  int fitness_window = 2;
  /// Chance per step that an excluded robot, searching at random, turns to a new heading.
  double tumble_probability = 0.05;
};

/// Where each robot searches (docs/controllers.md).
enum class SearchPartition {
  /// Its Voronoi cell among the start positions, then the others (Algorithm 1, lines
  /// 9-10), with work sharing's balanced help where BcParams::share_work says so.
  kVoronoi,
  /// Every uncovered cell of the field, for every robot.
  kNone,
  /// A power diagram of the start positions balanced by finishing time, trip included
  /// (agent/core/balanced_partition.hpp), then the others as with kVoronoi. Lockstep only
  /// for now.
  kBalanced,
};

/// Which robot traps which known target (docs/controllers.md).
enum class TargetAssignment {
  /// Algorithm 2, line 3: each target floor(n / nr) of the n live robots, nearest first
  /// (agent/core/trapping.hpp, assign_targets); robots kept back for targets still to
  /// find (TrappingSpec::expected_targets).
  kShares,
  /// Every live robot its nearest known target, with no quota (assign_nearest): what a
  /// swarm does that does not share out its robots. Not with expected_targets, as it
  /// keeps nobody back to search.
  kNearest,
};

/// Which controller drives the agents and its parameters.
struct ControllerSpec {
  std::string name = "bc";
  SearchPartition partition = SearchPartition::kVoronoi;
  TargetAssignment assignment = TargetAssignment::kShares;
  BcParams bc;
  GrnParams grn;
  ApfParams apf;
  AcoParams sacodm;
  ScoutParams msac;
  RdpsoParams rdpso;
};

/// Robot set: how many, where they start, and their bodies.
struct RobotsSpec {
  int count = 10;
  /// Explicit start positions (m, mission frame); empty means uniform random from the seed.
  std::vector<Vec2> positions;
  /// Keep random starts at least this far from the field's edges (m).
  double placement_margin = 0.0;
  /// Body radius (m); centres closer than twice this are a collision.
  double body_radius = 0.05;
  /// Speed limit (m per step); 0 means one grid length per step (docs/spec.md).
  double max_speed = 0.0;
  /// Range (m) of the collision-avoidance sensing of robots and target bodies; 0: auto
  /// (MissionConfig::proximity_range()).
  double proximity_range = 0.0;
};

/// How a target or an obstacle moves: not at all, at a constant velocity (reflected at
/// the field's edges), or around a loop of waypoints.
struct MotionSpec {
  /// Constant velocity (m per step); used when `waypoints` is empty.
  Vec2 velocity{0.0, 0.0};
  /// Loop start -> waypoints[0] -> ... -> back to the start, at `speed` (m per step).
  std::vector<Vec2> waypoints;
  double speed = 0.0;

  bool moving() const { return top_speed() > 0.0; }
  /// Speed (m per step) of the motion: `speed` on waypoints, else |velocity|.
  double top_speed() const { return !waypoints.empty() ? speed : velocity.norm(); }
};

struct TargetSpec {
  int id = 0;
  /// Start position (m, mission frame).
  Vec2 position{0.0, 0.0};
  double body_radius = 0.1;
  MotionSpec motion;
};

/// An obstacle: a circle (radius > 0) or a convex polygon (vertices counter-clockwise, in
/// the mission frame at the start). Its reference point (the circle's centre, the mean of
/// the polygon's vertices) follows `motion`.
struct ObstacleSpec {
  int id = 0;
  Vec2 centre{0.0, 0.0};
  double radius = 0.0;
  std::vector<Vec2> vertices;
  MotionSpec motion;
};

/// The robots' proximity ring (world/core/obstacle_geometry.hpp: ray_ring).
struct ObstacleSensingSpec {
  /// Rays, evenly spaced around the robot.
  int rays = 32;
  /// Reach (m) of the rays; 0: twice the sensing range R, so that a robot sees what it
  /// could run into within one step of L = R sqrt(2) (the coverage sensing alone could not).
  double range = 0.0;
  /// Standard deviation (m) of the range error of a reading.
  double range_noise = 0.0;
};

/// Target trapping (paper Algorithm 2).
struct TrappingSpec {
  bool enabled = false;
  /// Set ring radius R_s (m).
  double ring_radius = 0.5;
  /// Start as soon as a target is known (else once the field is covered, the paper).
  bool start_when_known = false;
  /// On the ring: |distance - R_s| <= ring_tolerance * R_s.
  double ring_tolerance = 0.1;
  /// End the run once the trap has held this many consecutive steps (0: run to max_steps).
  int hold_steps = 0;
  /// Targets the mission expects (0: whatever is known). While fewer are known, each
  /// known one gets n / expected_targets robots and the others keep searching. Also
  /// without trapping: while fewer are known, robots with nothing left to cover roam.
  int expected_targets = 0;
};

struct TerminationSpec {
  /// End the run at the first step at which every free cell was visited.
  bool stop_on_full_coverage = true;
  /// A run that ends without full coverage is a failed run (non-zero exit).
  bool require_full_coverage = true;
  /// Hard limit on world steps.
  int max_steps = 100000;
  /// End the run at the first step at whose end every target had been detected (the
  /// search time of E8, docs/spec.md).
  bool stop_when_all_detected = false;
};

/// Lockstep and middleware settings.
struct LockstepSpec {
  /// DDS domain id of the run.
  int domain_id = 0;
  /// Agents exchange coverage deltas every this many steps (1 = every step); 0 = auto:
  /// max(10, ceil(robots / 2)) (exchange_period()), so the exchange costs about 2N
  /// deliveries per step, not N^2 / 10.
  int exchange_period = 10;
  /// The world waits this long (ms) for a robot's command before it holds still.
  int command_timeout_ms = 3000;
  /// An agent waits this long (ms) for a live peer's delta at an exchange before it goes
  /// on without it (scenario.proto Lockstep.peer_timeout_ms); 0: as long as for the world.
  int peer_timeout_ms = 0;
  /// The deltas go through the world, bundled (scenario.proto Lockstep.coverage_relay).
  /// The scenario loader sets it in lockstep unless the scenario says false, and clears it
  /// on the wall clock.
  bool coverage_relay = false;
};

/// How the processes keep time (scenario.proto Clock).
struct ClockSpec {
  /// kLockstep: the world hands out every step and waits for the commands (deterministic).
  /// kWall: every process runs free on its own monotonic clock (docs/robot-bridge.md).
  enum class Mode { kLockstep, kWall };
  Mode mode = Mode::kLockstep;
  /// Control rate (Hz) in kWall: a step is one period of 1 / rate_hz s.
  double rate_hz = 20.0;
  /// Sensing or commands older than this (s) are stale: the agent commands zero, the
  /// robot holds still.
  double stale_after_s = 0.5;
  /// The agent partitions with the peers heard of this long (s) after its first sensing.
  double startup_s = 3.0;
  /// Sensing silent this long (s) after it came once: the robot is lost, and its agent
  /// leaves the swarm (kExitRobotLost) so the others take over its cells.
  double robot_lost_after_s = 2.0;
  bool wall() const { return mode == Mode::kWall; }
  /// The control period (s).
  double period_s() const { return 1.0 / rate_hz; }
  /// Periods a command may end up applied for: its own, one more for a lost or late
  /// sensing frame or command, one for the jitter of two free-running clocks, and the
  /// link's latency twice, on the sensing the agent decides by and on the command (the
  /// agent keeps clear of its neighbours over all of them; counted once, 50 ms at 20 Hz
  /// made a contact in two of three 40 x 40 runs, twice none).
  template <class Link>
  Step hold_periods(const Link& link) const {
    return 3 + static_cast<Step>(std::ceil(2.0 * link.latency_ms / 1000.0 * rate_hz));
  }
  /// stale_after_s in whole periods (at least 1).
  Step stale_steps() const { return static_cast<Step>(std::max(1.0, std::ceil(stale_after_s * rate_hz))); }
};

/// Measurement noise of the wall-clock world's sensing (Gaussian sigmas; 0: none).
struct NoiseSpec {
  /// m on the reported position, rad on the heading.
  double odometry_sigma = 0.0;
  double heading_sigma = 0.0;
  /// m on robot and target ranges, rad on their bearings.
  double range_sigma = 0.0;
  double bearing_sigma = 0.0;
  bool any() const { return odometry_sigma > 0.0 || heading_sigma > 0.0 || range_sigma > 0.0 || bearing_sigma > 0.0; }
};

/// A simulated radio in wall-clock mode: samples dropped with probability loss_pct / 100
/// at their receiver and delivered latency_ms late.
struct LinkSpec {
  double latency_ms = 0.0;
  double loss_pct = 0.0;
  bool any() const { return latency_ms > 0.0 || loss_pct > 0.0; }
};

/// A scheduled failure: robot `robot` fails at the start of step `step` (the world drops
/// it from then on). kKill: the launcher kills its agent process with SIGKILL; kStop: it
/// stops it (SIGSTOP) and lets it go on (SIGCONT) `stop_steps` steps later, when the agent
/// reads that it was declared dead.
/// kMotors, kBlind: hardware failures the world simulates while the agent process lives:
/// the robot no longer moves, or its sensing frames are empty (odometry still works).
struct FailureSpec {
  /// kLost is never scheduled: the world records it for a robot whose process vanished
  /// (its lease expired and it missed its command deadline).
  enum class Kind { kKill, kStop, kMotors, kBlind, kLost };
  int robot = 0;
  int step = 1;
  Kind kind = Kind::kKill;
  int stop_steps = 0;
  /// The robot is gone for the swarm (kill, stop); else it lives on, impaired.
  bool declares_dead() const { return kind == Kind::kKill || kind == Kind::kStop || kind == Kind::kLost; }
};

/// "kill", "stop", "motors", "blind" or "lost".
inline const char* failure_kind_name(FailureSpec::Kind kind) {
  switch (kind) {
    case FailureSpec::Kind::kKill:
      return "kill";
    case FailureSpec::Kind::kStop:
      return "stop";
    case FailureSpec::Kind::kMotors:
      return "motors";
    case FailureSpec::Kind::kBlind:
      return "blind";
    case FailureSpec::Kind::kLost:
      return "lost";
  }
  return "kill";
}

/// True if a failure recorded as `name` (failure_kind_name) takes the robot out for good.
inline bool declares_dead(const std::string& name) {
  for (auto kind : {FailureSpec::Kind::kKill, FailureSpec::Kind::kStop, FailureSpec::Kind::kMotors,
                    FailureSpec::Kind::kBlind, FailureSpec::Kind::kLost}) {
    if (name == failure_kind_name(kind)) return FailureSpec{0, 0, kind, 0}.declares_dead();
  }
  return false;
}

/// A scheduled restart: robot `robot`'s agent, killed earlier (FailureSpec kKill), is
/// started again and rejoins the swarm with the shared state a peer hands it (a snapshot
/// after an exchange). It is back from MissionConfig::rejoin_step(), the step after the
/// first exchange at or after `step` - 1.
struct RestartSpec {
  int robot = 0;
  int step = 1;
};

/// Where an agent learns its pose (docs/localization.md).
struct LocalizationSpec {
  enum class Mode {
    /// The world gives each robot its pose in the mission frame (the paper's tables).
    kMission,
    /// The paper's step 1: odometry from (0, 0, 0) in the robot's own frame, range and
    /// bearing to robots and markers; the swarm agrees on one frame at the start.
    kRelative,
  };
  Mode mode = Mode::kMission;
  /// Reach (m) of the ranging to robots and markers (0: the field's diagonal, every
  /// robot and marker in reach).
  double range = 0.0;
  /// The markers' surveyed places (m, mission frame); none given: the field's corners.
  std::vector<Vec2> markers;
  /// An agent counts a cell as sensed by itself only where its centre came within R less
  /// `coverage_sigmas` of its position sigma, and at least `coverage_margin` (m), of the
  /// path it estimates: its pose errors would otherwise leave cells it believes sensed
  /// unsensed, and nobody would go back for them.
  double coverage_sigmas = 4.0;
  double coverage_margin = 0.0;
  bool relative() const { return mode == Mode::kRelative; }
};

/// K robots that die at steps drawn from the scenario seed (expand_random_failures).
struct RandomFailuresSpec {
  int count = 0;
  int first_step = 1;
  int last_step = 1000;
};

/// Coverage samples a robot's path at most this share of R apart (common/disk_sweep.hpp).
inline constexpr double kSweepSampleShare = 0.5;

/// The least share of R within which an agent counts its own visits, however unsure of its
/// pose: a lane line passes within 0.71 R of its rows' centres (agent/core/lanes.hpp), so a
/// smaller disk would count none of them and the agent would sweep its lanes forever.
inline constexpr double kMinOwnVisitShare = 0.75;

struct MissionConfig {
  std::string name = "default";
  std::uint64_t seed = 1;
  FieldSpec field;
  /// Sensing range R (m).
  double sensing_range = 0.8;
  RobotsSpec robots;
  ControllerSpec controller;
  std::vector<TargetSpec> targets;
  std::vector<ObstacleSpec> obstacles;
  ObstacleSensingSpec obstacle_sensing;
  TrappingSpec trapping;
  TerminationSpec termination;
  LockstepSpec lockstep;
  std::vector<FailureSpec> failures;
  /// Drawn into `failures` once the seed and robot count are final (mission options).
  RandomFailuresSpec random_failures;
  std::vector<RestartSpec> restarts;
  ClockSpec clock;
  NoiseSpec noise;
  LinkSpec link;
  LocalizationSpec localization;

  /// The markers after resolving the default: the field's corners.
  std::vector<Vec2> markers() const {
    if (!localization.markers.empty()) return localization.markers;
    return {Vec2(0.0, 0.0), Vec2(field.width, 0.0), Vec2(field.width, field.height), Vec2(0.0, field.height)};
  }
  /// The reach (m) within which an agent whose position has sigma `position_sigma` (m)
  /// counts its own visits: R with localization { mode: MISSION }. With RELATIVE, a point
  /// of its estimated path lies within the margin of the true path's point at the same
  /// share of the step, and the world samples the true path at its own points, up to a
  /// quarter of R from that one (the two paths' lengths differ, so their samples do): a
  /// centre within sqrt(R^2 - (R/4)^2) - margin of the estimate is within R of one of
  /// the world's samples. Never less than kMinOwnVisitShare of R.
  double own_visit_range(double position_sigma) const {
    if (!localization.relative()) return sensing_range;
    const double margin = std::max(localization.coverage_margin, localization.coverage_sigmas * position_sigma);
    const double half_spacing = 0.5 * kSweepSampleShare * sensing_range;
    const double aligned = std::sqrt(sensing_range * sensing_range - half_spacing * half_spacing);
    return std::max(kMinOwnVisitShare * sensing_range, aligned - margin);
  }
  /// Reach (m) of the ranging after resolving auto (0): the field's diagonal.
  double ranging_range() const {
    return localization.range > 0.0 ? localization.range : std::hypot(field.width, field.height);
  }
  /// Grid length L = R * sqrt(2) (m), docs/spec.md.
  double grid_length() const { return sensing_range * std::sqrt(2.0); }
  /// Steps between coverage exchanges after resolving "auto" (0): max(10, ceil(N / 2))
  /// for N robots, so the N (N - 1) deltas of an exchange cost at most about 2 N
  /// deliveries per step, linear in N instead of quadratic (docs/results.md, "Lockstep speed").
  int exchange_period() const {
    return lockstep.exchange_period > 0 ? lockstep.exchange_period : std::max(10, (robots.count + 1) / 2);
  }
  /// The step from which a restarted robot is back: the first step at or after the
  /// requested one that follows an exchange step (the snapshot is of that exchange).
  Step rejoin_step(const RestartSpec& restart) const {
    const auto k = static_cast<Step>(exchange_period());
    const auto after = static_cast<Step>(std::max(restart.step, 1) - 1);
    return (after + k - 1) / k * k + 1;
  }
  /// Every scheduled return: restarted robots (RestartSpec) and robots stopped on
  /// schedule (FailureSpec kStop), which rejoin under a new incarnation once they go on:
  /// back from rejoin_step of the step after their stop ends. (robot, step it is back.)
  std::vector<std::pair<RobotId, Step>> rejoins() const {
    std::vector<std::pair<RobotId, Step>> out;
    for (const auto& r : restarts) out.emplace_back(static_cast<RobotId>(r.robot), rejoin_step(r));
    for (const auto& f : failures) {
      if (f.kind != FailureSpec::Kind::kStop) continue;
      out.emplace_back(static_cast<RobotId>(f.robot), rejoin_step(RestartSpec{f.robot, f.step + f.stop_steps + 1}));
    }
    return out;
  }
  /// The step robot `robot` is back at (rejoins()), if it is scheduled to come back.
  std::optional<Step> rejoin_of(RobotId robot) const {
    for (const auto& [id, step] : rejoins()) {
      if (id == robot) return step;
    }
    return std::nullopt;
  }
  /// Reach (m) of the obstacle rays after resolving the default (0).
  double obstacle_range() const { return obstacle_sensing.range > 0.0 ? obstacle_sensing.range : 2.0 * sensing_range; }
  /// Effective speed limit (m per step).
  double max_speed() const { return robots.max_speed > 0.0 ? robots.max_speed : grid_length(); }
  /// Centre distance (m) a robot keeps from another robot: two bodies and a body's margin.
  double robot_clearance() const { return 3.0 * robots.body_radius; }
  /// Range (m) of the collision-avoidance sensing after resolving auto (0): the smallest
  /// at which no two robots can meet unseen, 2 max_speed + robot_clearance (two robots
  /// farther apart end a step at least robot_clearance apart; closer ones see each other
  /// and each takes at most half the gap), and at least R.
  /// On the wall clock a command may hold for ClockSpec::hold_periods steps: robots that
  /// far apart must see each other.
  double proximity_range() const {
    if (robots.proximity_range > 0.0) return robots.proximity_range;
    const double steps = clock.wall() ? static_cast<double>(clock.hold_periods(link)) : 1.0;
    return std::max(sensing_range, 2.0 * steps * max_speed() + robot_clearance());
  }
};

}  // namespace swarm
