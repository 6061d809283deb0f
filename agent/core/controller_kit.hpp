#pragma once
/// What every controller may use, whatever its algorithm: the repulsion of Eqs. 3-4, the
/// clearance planes and their projection, the obstacles' push, the limits every command
/// goes through (apply_limits), and the search for the nearest uncovered cells.
#include <vector>

#include "agent/core/controller.hpp"
#include "agent/core/lanes.hpp"

namespace swarm {

/// A cell the robot may still search (Algorithm 1's M_i): still at C = A0, not blocked,
/// and in its own Voronoi cell, or in any other once the own cell has no C = A0 left
/// (lines 9-10) if the area says so.
bool cell_wanted(CellIndex cell, const CoverageReplica& coverage, const SearchArea& area);

/// Repulsion D_i of Eqs. 3-4: the sum of unit vectors pointing away from each neighbour.
/// @param offsets neighbour positions relative to the robot (m). Coincident ones are skipped.
Vec2 repulsion(const std::vector<Vec2>& offsets);

/// One constraint on a step (m per step): its component along `toward` (a unit vector
/// to the thing kept clear of) at most `allowed` (m; negative: the robot must back off).
struct ClearancePlane {
  Vec2 toward{0.0, 0.0};
  double allowed = 0.0;
};

/// Planes that take at most half of the free gap toward each of `offsets` (m, from the
/// robot) down to a centre distance `clearance` (m): for things that keep clear by the
/// same rule (robots that sense each other: the two centres stay at least `clearance`
/// apart after the step) or that stand still.
void add_half_gap_planes(std::vector<ClearancePlane>& planes, const std::vector<Vec2>& offsets, double clearance);

/// Planes for bodies that do not give way (targets): the whole free gap in the body's
/// moving frame once its velocity is known, so the robot backs off a body coming at it;
/// at a first reading, with no velocity yet, the gap less the most such a body can close
/// in a step, `speed_limit` (m per step).
void add_moving_body_planes(std::vector<ClearancePlane>& planes, const std::vector<MovingBody>& bodies,
                            double clearance, double speed_limit);

/// Planes that keep a displacement from `position` (m, mission frame) inside the field.
/// The field's edge is a wall that stops a robot: a displacement cut there loses its
/// component across the edge and keeps the one along it, and that one may point at a
/// neighbour whose half-gap plane counted on the part the wall took away.
void add_field_edge_planes(std::vector<ClearancePlane>& planes, const Vec2& position, const FieldSpec& field);

/// The velocity closest to `velocity` that keeps every plane, by cyclic projection; if
/// that has not settled after a few rounds (many neighbours in a crowd), the velocity
/// scaled down until every plane that holds at rest holds. A plane already broken at rest
/// only ever pushes away.
Vec2 keep_clearance(Vec2 velocity, const std::vector<ClearancePlane>& planes);

/// keep_clearance with the half-gap planes of `offsets`.
Vec2 keep_clearance(Vec2 velocity, const std::vector<Vec2>& offsets, double clearance);

/// Nearest uncovered cells of the search area: every cell whose aim point (Lanes::aim:
/// the centre, or its column on its lane line) is within `tolerance` (m) of the minimum
/// distance to `from`; or, while the area's first_run holds one, the nearer end of that
/// run. Empty when the area has no uncovered cell.
/// @param skip cells to leave out (increasing), or none
std::vector<CellIndex> nearest_uncovered(const Grid& grid, const Lanes& lanes, const CoverageReplica& coverage,
                                         const SearchArea& area, const Vec2& from, double tolerance,
                                         const std::vector<CellIndex>* skip = nullptr);

/// Artificial repulsion from obstacle readings (Table II), a velocity (m per step) added
/// to Eq. 2: away from the hit points, zero at the sensing range `range` and `max_speed`
/// from `clearance` (m) inwards, so a robot backs off an obstacle coming at it.
/// @param hits obstacle hit points relative to the robot (m)
Vec2 obstacle_repulsion(const std::vector<Vec2>& hits, double range, double clearance, double max_speed);

/// Whether an obstacle hit lies in the corridor ahead of the robot along the unit vector
/// `direction`: nearer than `reach` (m) along it and within `half_width` (m) of its line.
bool obstacle_ahead(const std::vector<Vec2>& hits, const Vec2& direction, double reach, double half_width);

/// The direction (unit vector) that follows an obstacle's boundary: along the tangent at
/// the nearest hit, with the obstacle on the right for `side` = +1 (counter-clockwise
/// around it) or on the left for `side` = -1, and steered toward the distance `keep` (m)
/// from it. Zero when there is no hit.
Vec2 boundary_direction(const std::vector<Vec2>& hits, int side, double keep);

/// The obstacles' repulsion (obstacle_repulsion) for a robot at `position` in `field`:
/// where it would push the robot out of the field, slid along the edge (at the same
/// speed), so a robot that an obstacle pushes against the edge escapes sideways instead
/// of being pinned.
Vec2 obstacle_push(const std::vector<Vec2>& hits, const Vec2& position, const FieldSpec& field, double range,
                   double clearance, double max_speed);

/// The limits every controller applies to its velocity (m per step): the obstacles'
/// push (obstacle_push, reach: half the grid's sensing range), the speed limit, then the
/// clearance from every robot sensed (within the proximity range; in the target's moving
/// frame while trapping a moving target), from obstacles and from target bodies.
Vec2 apply_limits(Vec2 velocity, const ControllerInput& in, const Grid& grid);

/// Random search: straight on at full speed, a new uniform heading with probability
/// `tumble_probability` per step and wherever the next step would leave the field.
class RandomRoam {
 public:
  /// The velocity (m per step) of this step for a robot at in.pose.
  Vec2 step(const ControllerInput& in, const FieldSpec& field, double tumble_probability, RandomStream& rng);

 private:
  Vec2 heading_{0.0, 0.0};
};

/// For controllers with no trapping rule of their own: the velocity (m per step, at most
/// `max_speed`, moving along with the target) to the nearest point of the goal's ring,
/// from `position` (m, swarm frame). Robots keep apart by apply_limits alone.
Vec2 approach_ring(const TrapGoal& goal, const Vec2& position, double max_speed);

}  // namespace swarm
