#include "agent/core/bc_controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "agent/core/trapping.hpp"
#include "common/angles.hpp"

namespace swarm {
namespace {

/// A goal the robot got stuck on this often (Algorithm 1's random turn did not free it:
/// a large obstacle lies between) is set aside for kSetAsideSteps, so the robot covers
/// the rest first and comes back from another side.
constexpr int kGiveUpAfterStuck = 10;
constexpr Step kSetAsideSteps = 300;
/// Following a boundary: at most this many steps per goal, and turning about after this
/// many steps stuck (a robot in the way, the field's edge), at most twice.
constexpr Step kFollowSteps = 1500;
constexpr int kFollowStuckTurnabout = 5;
constexpr int kFollowTurnabouts = 2;

/// Unsigned angle (rad) between two non-zero vectors.
double angle_between(const Vec2& u, const Vec2& v) {
  const double cross = u.x() * v.y() - u.y() * v.x();
  return std::abs(std::atan2(cross, u.dot(v)));
}

}  // namespace

BcController::BcController(const BcParams& params, const Grid& grid)
    : params_(params), grid_(&grid), lanes_(grid, params.sweep_lanes, grid.sensing_range()) {}

Vec2 BcController::aim_for(CellIndex goal, const Vec2& p, const ControllerInput& in) const {
  const Vec2 aim = lanes_.aim(goal);
  const double l = grid_->cell_length();
  if (!lanes_.enabled() || (aim - p).norm() > 2.0 * l) return aim;  // no lanes, or a trip
  const int col = grid_->col_of(goal);
  const auto rows = lanes_.rows(lanes_.lane_of(goal));
  const int first = rows.first;  // plain ints: clang 14 cannot capture structured bindings
  const int last = rows.second;
  auto open = [&](int c) {  // the lane still has work in column c
    if (c < 0 || c >= grid_->cols()) return false;
    for (int row = first; row <= last; ++row) {
      if (cell_wanted(grid_->index(c, row), *in.coverage, in.area)) return true;
    }
    return false;
  };
  auto edge = [&](int side) {  // where the sweep of the goal column ends on that side
    // At the field's edge: short of it by Lanes::edge_inset, the strip still reaching it.
    // Inside: short of the column's edge by Lanes::end_inset, so the disk there stays off
    // the next column's centre while the strip sensed still meets that of a sweep from
    // the other side.
    if (!grid_->contains(col + side, grid_->row_of(goal))) {
      const double inset = lanes_.edge_inset(lanes_.lane_of(goal));
      return Vec2(side > 0 ? grid_->field().width - inset : inset, aim.y());
    }
    return Vec2(aim.x() + side * (0.5 * l - lanes_.end_inset()), aim.y());
  };
  const int onward = heading_.x() >= 0.0 ? 1 : -1;
  if (!lanes_.near_line(p, goal, 0.25 * l)) {
    // Arriving from off the lane (not only pushed off its line by a neighbour): the sweep starts at the goal column's
    // back edge, so the strip behind it is not left to the disk at one point.
    const bool right = open(col + 1);
    const bool left = open(col - 1);
    const int ahead = right && !left ? 1 : left && !right ? -1 : onward;
    return edge(-ahead);
  }
  const double dx = aim.x() - p.x();
  const int ahead = dx > 1e-9 ? 1 : dx < -1e-9 ? -1 : onward;
  return open(col + ahead) ? aim : edge(ahead);
}

int BcController::settled_neighbours(CellIndex cell, const CoverageReplica& coverage, const SearchArea& area) const {
  const int col = grid_->col_of(cell);
  const int row = grid_->row_of(cell);
  int settled = 0;
  for (int dr = -1; dr <= 1; ++dr) {
    for (int dc = -1; dc <= 1; ++dc) {
      if (dr == 0 && dc == 0) continue;
      if (!grid_->contains(col + dc, row + dr) || !cell_wanted(grid_->index(col + dc, row + dr), coverage, area))
        ++settled;
    }
  }
  return settled;
}

CellIndex BcController::choose(const std::vector<CellIndex>& all, const ControllerInput& in, RandomStream& rng,
                               ControllerOutput& out) const {
  std::vector<CellIndex> candidates = all;
  if (params_.frontier_bias && candidates.size() > 1) {
    std::vector<int> score(candidates.size());
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      score[i] = settled_neighbours(candidates[i], *in.coverage, in.area);
    }
    const int top = *std::max_element(score.begin(), score.end());
    std::vector<CellIndex> kept;
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      if (score[i] == top) kept.push_back(candidates[i]);
    }
    candidates.swap(kept);
  }
  if (candidates.size() == 1) return candidates.front();
  const Vec2& p = in.pose.position;
  // Algorithm 1, line 5: keep moving straight when the current direction leads to one.
  if (heading_.squaredNorm() > 0.0) {
    for (CellIndex c : candidates) {
      if (angle_between(heading_, lanes_.aim(c) - p) <= params_.straight_tolerance_rad) {
        out.mode = kModeStraight;
        return c;
      }
    }
  }
  // Eq. 5 with nu = 0: a turn, smaller |theta| more likely, theta ~ N(0, sigma^2).
  std::vector<double> weights(candidates.size(), 1.0);
  if (heading_.squaredNorm() > 0.0) {
    const double s2 = 2.0 * params_.turn_sigma_rad * params_.turn_sigma_rad;
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      const double theta = angle_between(heading_, lanes_.aim(candidates[i]) - p);
      weights[i] = std::exp(-theta * theta / s2) + 1e-12;
    }
  }
  std::discrete_distribution<std::size_t> pick(weights.begin(), weights.end());
  return candidates[pick(rng)];
}

Vec2 BcController::repulsion_with_tumble(const std::vector<Vec2>& offsets, RandomStream& rng) const {
  Vec2 d = repulsion(offsets);
  for (const Vec2& o : offsets) {
    if (o.norm() > 1e-9) continue;
    std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
    const double a = angle(rng);
    d += Vec2(std::cos(a), std::sin(a));
  }
  return d;
}

ControllerOutput BcController::trap_step(const ControllerInput& in, RandomStream& rng) {
  const Vec2& p = in.pose.position;
  const TrapGoal& goal = *in.trap;
  if (goal.search_radius) return roam_step(in, rng, std::make_pair(goal.search_centre, *goal.search_radius));
  const double off_ring = std::abs((p - goal.target).norm() - goal.ring_radius);
  const Vec2 direction = ring_gradient(p, goal.target, goal.ring_radius);
  const double b = params_.b > 0.0 ? params_.b : in.max_speed;
  // Eq. 2 with delta = grad(T(i)); the step toward the ring is capped by the distance to
  // it, so a robot settles where the neighbours' push balances the pull (Eq. 11).
  // In the target's moving frame (its velocity added), so the angle around it is kept.
  Vec2 velocity = goal.target_velocity + direction * std::min(b, off_ring) +
                  params_.a * repulsion_with_tumble(in.neighbour_offsets, rng);
  // Spacing from the unseen ring-mates: only the part along the ring (tangential), so
  // they spread the robots around the target without pushing them off the ring.
  const Vec2 radial = p - goal.target;
  if (!goal.unseen_mates.empty() && radial.norm() > 1e-12) {
    std::vector<Vec2> offsets;
    for (const Vec2& m : goal.unseen_mates) offsets.push_back(m - p);
    const Vec2 tangent(-radial.y() / radial.norm(), radial.x() / radial.norm());
    velocity += params_.a * repulsion(offsets).dot(tangent) * tangent;
  }
  // On the ring the other robots of the target crowd in, and one just beyond R is not
  // sensed. A step that ends within R/2 beyond the ring (where a ring robot could be
  // touched) is at most (R - clearance) / 2 relative to the target, so two robots that
  // do this cannot meet within it before they see each other; the approach from farther
  // out keeps full speed.
  const double range = grid_->sensing_range();
  const double approach_cap = 0.5 * (range - in.robot_clearance);
  Vec2 relative = velocity - goal.target_velocity;
  if ((p + velocity - goal.target).norm() < goal.ring_radius + 0.5 * range && relative.norm() > approach_cap) {
    relative *= approach_cap / relative.norm();
    velocity = goal.target_velocity + relative;
  }
  heading_ = direction.squaredNorm() > 0.0 ? direction : heading_;
  return free_move(velocity, in);
}

ControllerOutput BcController::free_move(const Vec2& velocity, const ControllerInput& in) {
  ControllerOutput out;
  out.command.velocity = limited(velocity, in);
  last_position_ = in.pose.position;
  last_step_length_ = out.command.velocity.norm();
  travel_goal_.reset();
  lane_end_.reset();
  return out;
}

Vec2 BcController::limited(Vec2 velocity, const ControllerInput& in) const {
  return apply_limits(velocity, in, *grid_);
}

ControllerOutput BcController::roam_step(const ControllerInput& in, RandomStream& rng,
                                         const std::optional<std::pair<Vec2, double>>& area) {
  const Vec2& p = in.pose.position;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  if (heading_.squaredNorm() == 0.0) {
    const double a = 2.0 * std::numbers::pi * unit(rng);
    heading_ = Vec2(std::cos(a), std::sin(a));
  }
  // Tumble about once every 50 steps (a run of about 50 L).
  if (unit(rng) < 0.02) {
    std::normal_distribution<double> turn(0.0, 2.0 * params_.turn_sigma_rad);
    heading_ = rotated(heading_, turn(rng));
  }
  double speed = in.max_speed;
  if (area) {
    speed = std::min(speed, 0.5 * (grid_->sensing_range() - in.robot_clearance));
    const Vec2 out = p - area->first;
    if (out.norm() > area->second && heading_.dot(out) > 0.0) {  // outside and going away: turn back
      std::normal_distribution<double> turn(0.0, params_.turn_sigma_rad);
      heading_ = rotated(Vec2(-out / out.norm()), turn(rng));
    }
  }
  const FieldSpec& f = grid_->field();
  const Vec2 next = p + heading_ * speed;
  if (next.x() < 0.0 || next.x() > f.width) heading_.x() = -heading_.x();
  if (next.y() < 0.0 || next.y() > f.height) heading_.y() = -heading_.y();
  return free_move(heading_ * speed + params_.a * repulsion_with_tumble(in.neighbour_offsets, rng), in);
}

void BcController::expire_set_aside(Step step) {
  for (std::size_t i = 0; i < set_aside_.size();) {
    if (set_aside_until_[i] > step) {
      ++i;
      continue;
    }
    set_aside_.erase(set_aside_.begin() + static_cast<std::ptrdiff_t>(i));
    set_aside_until_.erase(set_aside_until_.begin() + static_cast<std::ptrdiff_t>(i));
  }
}

void BcController::note_stuck(const std::optional<CellIndex>& goal, bool stuck, Step step) {
  if (goal != pursued_) {
    pursued_ = goal;
    stuck_on_pursued_ = 0;
  }
  if (!goal || !stuck || ++stuck_on_pursued_ < kGiveUpAfterStuck) return;
  set_aside(*goal, step);
}

void BcController::set_aside(CellIndex goal, Step step) {
  const auto at = std::upper_bound(set_aside_.begin(), set_aside_.end(), goal);
  if (at != set_aside_.begin() && *(at - 1) == goal) return;
  set_aside_until_.insert(set_aside_until_.begin() + (at - set_aside_.begin()), step + kSetAsideSteps);
  set_aside_.insert(at, goal);
  pursued_.reset();
  travel_goal_.reset();
  follow_.reset();
}

bool BcController::obstacle_on_the_way(const ControllerInput& in, const Vec2& direction, double distance) const {
  const double range = grid_->sensing_range();
  return obstacle_ahead(in.obstacle_offsets, direction, std::min(distance, range), 0.5 * range);
}

void BcController::maybe_start_follow(CellIndex goal, const Vec2& aim, bool stuck, const ControllerInput& in) {
  const Vec2 to_goal = aim - in.pose.position;
  const double distance = to_goal.norm();
  const double range = grid_->sensing_range();
  if (follow_ || !stuck || distance < 1e-9) return;
  const Vec2 direction = to_goal / distance;
  if (!obstacle_on_the_way(in, direction, distance)) return;
  // The way round that starts closer to the goal's direction.
  const Vec2 left = boundary_direction(in.obstacle_offsets, 1, 0.5 * range);
  const Vec2 right = boundary_direction(in.obstacle_offsets, -1, 0.5 * range);
  follow_ =
      BoundaryFollow{goal, left.dot(direction) >= right.dot(direction) ? 1 : -1, distance, in.step + kFollowSteps};
}

std::optional<ControllerOutput> BcController::follow_step(const Vec2& aim, bool stuck, const ControllerInput& in) {
  BoundaryFollow& f = *follow_;
  const Vec2& p = in.pose.position;
  const double range = grid_->sensing_range();
  const Vec2 to_goal = aim - p;
  const double distance = to_goal.norm();
  if (distance < 1e-9 || in.step >= f.until) {
    if (distance >= 1e-9) set_aside(f.goal, in.step);
    follow_.reset();
    return std::nullopt;
  }
  const Vec2 direction = to_goal / distance;
  if (distance < f.start_distance - grid_->cell_length() && !obstacle_on_the_way(in, direction, distance)) {
    follow_.reset();  // round it: on to the goal
    return std::nullopt;
  }
  if (stuck && ++f.stuck >= kFollowStuckTurnabout) {
    f.stuck = 0;
    if (++f.turnabouts > kFollowTurnabouts) {
      set_aside(f.goal, in.step);
      return std::nullopt;
    }
    f.side = -f.side;
  }
  Vec2 along = boundary_direction(in.obstacle_offsets, f.side, 0.5 * range);
  // Lost sight of the boundary (past a corner): turn toward the side it was on.
  if (along.squaredNorm() == 0.0) {
    along = heading_.squaredNorm() > 0.0 ? rotated(heading_, -f.side * 0.25 * std::numbers::pi) : direction;
  }
  // At most half the sensing range a step, so that the rays keep the boundary in sight
  // round a polygon's corner.
  const double speed = std::min(in.max_speed, 0.5 * range);
  ControllerOutput out;
  out.goal = f.goal;
  const Vec2 velocity = along * speed;
  last_step_length_ = velocity.norm();
  out.command.velocity = limited(velocity, in);
  heading_ = along;
  travel_goal_.reset();
  lane_end_.reset();
  return out;
}

std::optional<ControllerOutput> BcController::aim_at_highest_concentration(const ControllerInput& in, bool stuck,
                                                                           RandomStream& rng, ControllerOutput& out,
                                                                           Vec2& aim) {
  const Vec2& p = in.pose.position;
  const double l = grid_->cell_length();
  if (lane_end_ && !stuck && (*lane_end_ - p).norm() > 0.05 * l) {
    aim = *lane_end_;  // finish the lane's strip, although its cells are counted
    return std::nullopt;
  }
  lane_end_.reset();
  std::optional<CellIndex> goal;
  if (follow_ && !cell_wanted(follow_->goal, *in.coverage, in.area)) follow_.reset();
  if (follow_) {
    if (auto out_follow = follow_step(lanes_.aim(follow_->goal), stuck, in)) return out_follow;
  }
  if (travel_goal_ && !stuck && cell_wanted(*travel_goal_, *in.coverage, in.area) &&
      (lanes_.aim(*travel_goal_) - p).norm() > 3.0 * l) {
    goal = travel_goal_;
  } else {
    travel_goal_.reset();
    const auto candidates = nearest_uncovered(*grid_, lanes_, *in.coverage, in.area, p, 1e-6 * l, &set_aside_);
    if (!candidates.empty()) {
      goal = choose(candidates, in, rng, out);
      if ((lanes_.aim(*goal) - p).norm() > 3.0 * l) travel_goal_ = goal;
    }
  }
  if (!goal) {  // nothing left to cover: hold still (out of an obstacle's way), or roam
    // Only goals set aside are left: roam meanwhile, so that the robot tries them
    // again from elsewhere.
    if (in.area.roam_when_done || !set_aside_.empty()) return roam_step(in, rng);
    last_step_length_ = 0.0;
    out.command.velocity = limited(Vec2(0.0, 0.0), in);
    return out;
  }
  out.goal = goal;
  note_stuck(goal, stuck, in.step);
  aim = aim_for(*goal, p, in);
  maybe_start_follow(*goal, aim, stuck, in);
  if (follow_) {
    if (auto out_follow = follow_step(aim, stuck, in)) return out_follow;
  }
  if ((aim - lanes_.aim(*goal)).squaredNorm() > 0.0) lane_end_ = aim;
  return std::nullopt;
}

ControllerOutput BcController::step(const ControllerInput& in, RandomStream& rng) {
  // A robot with a target to trap follows Algorithm 2 instead.
  if (in.trap) return trap_step(in, rng);
  // Line 1 is the agent's: the swarm's frame (agree_frame), C = A0 on every cell (Eq. 1,
  // CoverageReplica) and the Voronoi cells (the search area's own cell). Line 2's
  // chemotaxis loop is the agent's step, one iteration (j = j + 1) per call. Line 3, C
  // halved on every cell the sensors cover (Eq. 7), is the agent's too: its replica
  // counts the visits along the path before this call.
  expire_set_aside(in.step);
  ControllerOutput out;
  const Vec2& p = in.pose.position;
  // Line 6's "trapped in a local optimum": the last step moved less than a share of
  // what was asked of it.
  const bool stuck = last_position_ && last_step_length_ > 1e-9 &&
                     (p - *last_position_).norm() < params_.stuck_fraction * last_step_length_;
  last_position_ = p;
  // Line 4: the nearest cells of the highest concentration, C = A0, and the direction
  // to them. Lines 9-10: while the own Voronoi cell has some (max(C_i) = A0) they are
  // its; then M_i is every cell at C = A0 (SearchArea, cell_wanted). A robot that follows
  // an obstacle's boundary, holds still or roams returns here.
  Vec2 aim;
  if (auto done = aim_at_highest_concentration(in, stuck, rng, out, aim)) return *done;
  const Vec2 to_goal = aim - p;
  const double distance = to_goal.norm();
  // Line 5: straight on toward the goal (the cell choice kept the heading where it could:
  // choose()). Line 6: trapped in a local optimum, a random turn (Eq. 5).
  Vec2 direction = distance > 1e-12 ? Vec2(to_goal / distance) : heading_;
  if (stuck) {
    std::normal_distribution<double> turn(0.0, params_.turn_sigma_rad);
    direction = rotated(direction, turn(rng));
    out.mode = kModeEscape;
  }
  // Line 8, Eq. 2: dN/dt = b delta + a D_i.
  const double b = params_.b > 0.0 ? params_.b : in.max_speed;
  Vec2 push = params_.a * repulsion_with_tumble(in.neighbour_offsets, rng);
  // On a lane line the neighbours push along it only: a robot pushed off its line would
  // not count the cells it passes (LaneSweep), and would sweep the lane again.
  if (lanes_.enabled() && !stuck && std::abs(aim.y() - p.y()) < 1e-9) push.y() = 0.0;
  Vec2 velocity = direction * std::min(b, distance) + push;
  // "Stuck" (line 6) compares the motion with the step the robot wanted, so a robot held
  // back by the clearance from a neighbour in its way (head-on on a lane) turns too.
  last_step_length_ = velocity.norm();
  velocity = limited(velocity, in);
  heading_ = direction;
  out.command.velocity = velocity;
  return out;
}

}  // namespace swarm
