#pragma once
/// The controller interface: every motion strategy (the paper's BC, baselines) sits behind
/// it and is chosen by name from the scenario.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "agent/core/coverage_replica.hpp"
#include "common/grid.hpp"
#include "common/mission.hpp"
#include "common/rng.hpp"
#include "common/types.hpp"

namespace swarm {

/// The search area an agent works on (Algorithm 1, M_i).
/// A stretch of one sweep lane: its columns first_col..last_col (agent/core/sweep_plan.hpp).
struct LaneRun {
  int lane = 0;
  int first_col = 0;
  int last_col = 0;
};

struct SearchArea {
  /// 1 for the grid cells of this robot's Voronoi cell.
  const std::vector<std::uint8_t>* own_cell = nullptr;
  /// Uncovered cells left in the own cell (0: search in other cells, line 10).
  int own_uncovered = 0;
  /// With nothing left in the own cell: search every other cell (true, the paper's line
  /// 10) or hold still (false: work sharing decided nobody needs this robot now).
  bool elsewhere_when_done = true;
  /// With nothing left to cover: roam (run and tumble) instead of holding still, to meet
  /// targets that moved through covered ground.
  bool roam_when_done = false;
  /// 1 for cells known to lie inside an obstacle (no visit needed), or none.
  const std::vector<std::uint8_t>* blocked = nullptr;
  /// How many of those are not covered.
  int blocked_uncovered = 0;
  /// The lane run to sweep first, or none: while it holds wanted cells the robot can
  /// reach, the goal is the nearer of its ends (WorkArea's sweep order).
  std::optional<LaneRun> first_run;
};

/// Trapping (Algorithm 2): the target this robot is assigned to and the set ring radius.
struct TrapGoal {
  int target_id = 0;
  /// Target position (m, swarm frame): own sensing if it sees it, else the shared estimate.
  Vec2 target{0.0, 0.0};
  /// Estimated target velocity (m per step): the robot moves along with it, so a moving
  /// target does not drag its ring to one side.
  Vec2 target_velocity{0.0, 0.0};
  /// R_s (m).
  double ring_radius = 0.5;
  /// Last known positions of the other robots on the same target that this robot does
  /// not sense now (m, swarm frame, from the exchanges): robots far apart on a ring
  /// still space out evenly, not only those within sensing range.
  std::vector<Vec2> unseen_mates;
  /// Set when nobody has seen the target for a while and this robot has reached where it
  /// was predicted to be: the robot then searches for it (run and tumble, slowly) within
  /// `search_radius` (m) of where it was last seen, `search_centre` (m, swarm frame),
  /// instead of ringing an empty point. A target on a loop comes back there.
  std::optional<double> search_radius;
  Vec2 search_centre{0.0, 0.0};
  /// The moving frame (m per step) in which the half-gap rule between ring-mates holds:
  /// any frame does, as long as all of them use the same one. Without noise it is the
  /// target's velocity, which all of them read alike; with noise each reads its own,
  /// so it is the velocity of the shared sightings, the same in every agent's replica.
  Vec2 frame_velocity{0.0, 0.0};
};

/// A body the robot senses that does not give way (a target): where it is and, once it
/// was sensed at two steps in a row, how it moves.
struct MovingBody {
  /// Position relative to the robot (m, swarm-frame axes).
  Vec2 offset{0.0, 0.0};
  /// Velocity (m per step) from its last two readings; empty at its first reading.
  std::optional<Vec2> velocity;
};

/// A robot the collision-avoidance sensing reports.
struct SensedRobot {
  /// Position relative to this robot (m, swarm-frame axes).
  Vec2 offset{0.0, 0.0};
  /// It traps the same target as this robot: both keep clear of each other in the
  /// target's moving frame (any other pair in the field's frame, so that the two halves
  /// of a gap are taken in the same frame).
  bool ring_mate = false;
};

/// Everything a controller may use for one decision.
struct ControllerInput {
  Step step = 0;
  /// Own pose in the swarm frame.
  Pose2 pose;
  /// Positions of the neighbours (robots sensed within R, the B_i of Eqs. 3-4) relative
  /// to this robot (m, swarm-frame axes).
  std::vector<Vec2> neighbour_offsets;
  /// Every other robot the collision-avoidance sensing reports (within the proximity
  /// range, those within R included): kept clear of.
  std::vector<SensedRobot> robots;
  const CoverageReplica* coverage = nullptr;
  SearchArea area;
  /// Speed limit (m per step).
  double max_speed = 0.0;
  /// Target bodies within the collision-avoidance range, to keep clear of.
  std::vector<MovingBody> target_bodies;
  /// The fastest a target of the mission moves (m per step, from the scenario): assumed
  /// of a target body at its first reading, before its own motion is known.
  double target_speed_limit = 0.0;
  /// Centre distances (m) to keep from a neighbour and from a target (bodies + margin).
  double robot_clearance = 0.0;
  double target_clearance = 0.0;
  /// Where the proximity rays hit obstacles, relative to this robot (m, swarm-frame axes).
  std::vector<Vec2> obstacle_offsets;
  /// Distance (m) to keep between the robot's centre and an obstacle (body + margin).
  double obstacle_clearance = 0.0;
  /// The fastest an obstacle of the mission moves (m per step, from the scenario; 0 when
  /// all stand still).
  double obstacle_speed_limit = 0.0;
  /// Set when the robot is trapping: the controller then ignores the search area.
  std::optional<TrapGoal> trap;
  /// This robot's id, and every robot's last known position (m, swarm frame, by id; this
  /// robot's included; empty: not known), as the exchanges told them.
  RobotId self = 0;
  const std::vector<std::optional<Vec2>>* positions = nullptr;
  /// This is an exchange step: every live agent holds the same replica and the same
  /// positions now, so what a controller computes from them alone all agents compute alike.
  bool exchange = false;
};

/// What a controller decided, with the reason kept for logs and tests.
struct ControllerOutput {
  VelocityCommand command;
  /// Cell the robot is heading for, if any.
  std::optional<CellIndex> goal;
  /// What the controller did this step, in its own words, for logs, recordings and tests
  /// (BC: "straight" for Algorithm 1's line 5, "escape" for line 6; empty: nothing to
  /// tell). Points at a literal: static storage.
  std::string_view mode;
  /// Named numbers the controller wants kept with the step (RDPSO: its fitness).
  std::vector<std::pair<std::string_view, double>> scalars;
};

class Controller {
 public:
  Controller() = default;
  /// Controllers hold pointers to the agent's grid and into their own parts (BC's lanes
  /// into the grid it was made for): they live where make_controller put them.
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;
  Controller(Controller&&) = delete;
  Controller& operator=(Controller&&) = delete;
  virtual ~Controller() = default;
  virtual std::string_view name() const = 0;
  /// One chemotaxis step. @param rng the robot's own random stream.
  virtual ControllerOutput step(const ControllerInput& in, RandomStream& rng) = 0;
};

/// Makes a controller for the mission's controller spec on the agent's grid (which
/// outlives it). @throws std::invalid_argument for parameters it cannot take.
using ControllerFactory = std::function<std::unique_ptr<Controller>(const ControllerSpec& spec, const Grid& grid)>;

/// Adds a controller to the registry under `name` (what `controller { name }` and
/// `--controller` select). The built-in ones (bc, apf, grn, sacodm, msac, rdpso) are always there; another
/// registers itself from its own file with SWARM_REGISTER_CONTROLLER.
/// @throws std::invalid_argument if `name` is empty or taken
void register_controller(const std::string& name, ControllerFactory factory);
/// The registered names, sorted.
std::vector<std::string> controller_names();
/// The registered names as one line, for errors: "apf, bc, grn, msac, rdpso, sacodm".
std::string controller_name_list();
/// @throws std::invalid_argument for an unknown name (naming the registered ones), or
///         what the factory throws.
std::unique_ptr<Controller> make_controller(const ControllerSpec& spec, const Grid& grid);

}  // namespace swarm

/// Registers controller class or factory `factory` under `name` at static initialization,
/// from the file that defines it: `SWARM_REGISTER_CONTROLLER("random_walk", make_walk);`.
/// The file must be linked as an object (a library's member that nothing references is
/// dropped by the linker, and its registration with it).
#define SWARM_REGISTER_CONTROLLER(name, factory) SWARM_REGISTER_CONTROLLER_AT(name, factory, __COUNTER__)
#define SWARM_REGISTER_CONTROLLER_AT(name, factory, n) SWARM_REGISTER_CONTROLLER_AT_(name, factory, n)
#define SWARM_REGISTER_CONTROLLER_AT_(name, factory, n)                \
  [[maybe_unused]] static const bool swarm_controller_registered_##n = \
      (::swarm::register_controller(name, factory), true)

namespace swarm {}  // namespace swarm
