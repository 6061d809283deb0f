#include "agent/core/controller_kit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

namespace swarm {
namespace {

/// How much more a metre across lanes counts than one along them (nearest_uncovered).
constexpr double kLaneChangeCost = 2.0;

/// False if wanted() is false for every cell, so no search is needed.
bool any_wanted(const Grid& grid, const CoverageReplica& coverage, const SearchArea& area) {
  if (area.own_uncovered == 0 && !area.elsewhere_when_done) return false;
  return coverage.covered_cells() + area.blocked_uncovered < static_cast<int>(grid.cell_count());
}

}  // namespace

bool cell_wanted(CellIndex cell, const CoverageReplica& coverage, const SearchArea& area) {
  if (!coverage.at_initial_concentration(cell) || (area.blocked && (*area.blocked)[cell])) return false;
  if (area.own_uncovered == 0) return area.elsewhere_when_done;
  return (*area.own_cell)[cell] != 0;
}

Vec2 repulsion(const std::vector<Vec2>& offsets) {
  Vec2 sum{0.0, 0.0};
  for (const Vec2& offset : offsets) {
    const double d = offset.norm();
    if (d > 1e-12) sum -= offset / d;  // Eq. 4: (N_i - N_m) / |N_i - N_m|, offset = N_m - N_i
  }
  return sum;
}

Vec2 obstacle_repulsion(const std::vector<Vec2>& hits, double range, double clearance, double max_speed) {
  Vec2 away(0.0, 0.0);
  double strongest = 0.0;
  for (const Vec2& h : hits) {
    const double d = h.norm();
    if (d < 1e-12 || d >= range) continue;
    const double w = std::clamp((range - d) / std::max(range - clearance, 1e-12), 0.0, 1.0);
    away -= w * h / d;
    strongest = std::max(strongest, w);
  }
  const double n = away.norm();
  return n > 1e-12 ? Vec2(away / n * (strongest * max_speed)) : Vec2(0.0, 0.0);
}

bool obstacle_ahead(const std::vector<Vec2>& hits, const Vec2& direction, double reach, double half_width) {
  for (const Vec2& h : hits) {
    const double along = h.dot(direction);
    const double across = std::abs(direction.x() * h.y() - direction.y() * h.x());
    if (along > 0.0 && along < reach && across < half_width) return true;
  }
  return false;
}

Vec2 boundary_direction(const std::vector<Vec2>& hits, int side, double keep) {
  const Vec2* nearest = nullptr;
  for (const Vec2& h : hits) {
    if (h.norm() > 1e-12 && (!nearest || h.norm() < nearest->norm())) nearest = &h;
  }
  if (!nearest) return Vec2(0.0, 0.0);
  const double d = nearest->norm();
  const Vec2 toward = *nearest / d;
  const Vec2 tangent = side > 0 ? Vec2(-toward.y(), toward.x()) : Vec2(toward.y(), -toward.x());
  // Toward the obstacle when farther than `keep`, away when nearer, at most 45 degrees.
  const double steer = std::clamp((d - keep) / std::max(keep, 1e-12), -1.0, 1.0);
  const Vec2 direction = tangent + steer * toward;
  return direction / direction.norm();
}

namespace {

/// The half-gap plane of one offset; none for a coincident one or without clearance.
ClearancePlane* add_half_gap_plane(std::vector<ClearancePlane>& planes, const Vec2& offset, double clearance) {
  const double d = offset.norm();
  if (clearance <= 0.0 || d < 1e-12) return nullptr;
  planes.push_back({offset / d, 0.5 * (d - clearance)});
  return &planes.back();
}

}  // namespace

void add_half_gap_planes(std::vector<ClearancePlane>& planes, const std::vector<Vec2>& offsets, double clearance) {
  for (const Vec2& o : offsets) add_half_gap_plane(planes, o, clearance);
}

void add_moving_body_planes(std::vector<ClearancePlane>& planes, const std::vector<MovingBody>& bodies,
                            double clearance, double speed_limit) {
  if (clearance <= 0.0) return;
  for (const auto& body : bodies) {
    const double d = body.offset.norm();
    if (d < 1e-12) continue;
    const Vec2 toward = body.offset / d;
    // After the step the body is at offset + w - v: its distance along `toward` stays at
    // least `clearance` while v . toward <= d - clearance + w . toward, and w . toward is
    // at least -speed_limit whatever w is.
    const double closing = body.velocity ? -body.velocity->dot(toward) : speed_limit;
    planes.push_back({toward, d - clearance - closing});
  }
}

void add_field_edge_planes(std::vector<ClearancePlane>& planes, const Vec2& position, const FieldSpec& field) {
  planes.push_back({Vec2(1.0, 0.0), field.width - position.x()});
  planes.push_back({Vec2(-1.0, 0.0), position.x()});
  planes.push_back({Vec2(0.0, 1.0), field.height - position.y()});
  planes.push_back({Vec2(0.0, -1.0), position.y()});
}

Vec2 keep_clearance(Vec2 velocity, const std::vector<Vec2>& offsets, double clearance) {
  std::vector<ClearancePlane> planes;
  add_half_gap_planes(planes, offsets, clearance);
  return keep_clearance(velocity, planes);
}

Vec2 keep_clearance(Vec2 velocity, const std::vector<ClearancePlane>& planes) {
  constexpr double kSlack = 1e-12;
  auto broken = [&](const Vec2& v) {
    for (const auto& h : planes) {
      if (v.dot(h.toward) > h.allowed + kSlack) return true;
    }
    return false;
  };
  // A correction for one half-plane may break another: project in rounds.
  for (int round = 0; round < 8 && broken(velocity); ++round) {
    for (const auto& h : planes) {
      const double toward = velocity.dot(h.toward);
      if (toward > h.allowed) velocity -= (toward - h.allowed) * h.toward;
    }
  }
  if (!broken(velocity)) return velocity;
  // Not settled: every half-plane with allowed >= 0 holds 0, so some fraction of the
  // velocity satisfies them all.
  double scale = 1.0;
  for (const auto& h : planes) {
    const double toward = velocity.dot(h.toward);
    if (h.allowed >= 0.0 && toward > h.allowed) scale = std::min(scale, h.allowed / toward);
  }
  return velocity * scale;
}

namespace {

/// nearest_uncovered's scan.
std::vector<CellIndex> nearest_wanted(const Grid& grid, const Lanes& lanes, const CoverageReplica& coverage,
                                      const SearchArea& area, const Vec2& from, double tolerance,
                                      const std::vector<CellIndex>* skip) {
  const int c0 = grid.col_at(from.x());
  const int r0 = grid.row_at(from.y());
  const double l = grid.cell_length();
  const int max_ring = std::max(grid.cols(), grid.rows());
  double best = std::numeric_limits<double>::infinity();
  std::vector<std::pair<double, CellIndex>> found;
  auto consider = [&](int col, int row) {
    if (!grid.contains(col, row)) return;
    const CellIndex cell = grid.index(col, row);
    if (!cell_wanted(cell, coverage, area)) return;
    if (skip && std::binary_search(skip->begin(), skip->end(), cell)) return;
    const Vec2 offset = lanes.aim(cell) - from;
    // On lanes a change of lane costs more than a step along one, so a robot finishes
    // its lane before it takes the next.
    const double d = lanes.enabled() ? std::hypot(offset.x(), kLaneChangeCost * offset.y()) : offset.norm();
    if (d > best + tolerance) return;
    best = std::min(best, d);
    found.emplace_back(d, cell);
  };
  for (int k = 0; k <= max_ring; ++k) {
    if (k == 0) {
      consider(c0, r0);
    } else {
      for (int dc = -k; dc <= k; ++dc) {
        consider(c0 + dc, r0 - k);
        consider(c0 + dc, r0 + k);
      }
      for (int dr = -k + 1; dr <= k - 1; ++dr) {
        consider(c0 - k, r0 + dr);
        consider(c0 + k, r0 + dr);
      }
    }
    // Every centre of ring k+1 is at least (k + 0.5) L away, less the offset of `from`
    // from its own cell centre (at most L along an axis when clamped at an edge), less
    // the offset of an aim point from its cell's centre (under R < L on a lane line).
    if (best + tolerance < (k - (lanes.enabled() ? 1.5 : 0.5)) * l) break;  // (kLaneChangeCost >= 1 only adds)
  }
  std::vector<CellIndex> out;
  for (const auto& [d, cell] : found) {
    if (d <= best + tolerance) out.push_back(cell);
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// The wanted cells of the run in its leftmost or its rightmost column that holds one,
/// whichever is nearer `from` (left on a tie); empty if none.
std::vector<CellIndex> lane_end(const Grid& grid, const Lanes& lanes, const CoverageReplica& coverage,
                                const SearchArea& area, const Vec2& from, const std::vector<CellIndex>* skip,
                                const LaneRun& run) {
  if (run.lane < 0 || run.lane >= lanes.count()) return {};
  const std::pair<int, int> rows = lanes.rows(run.lane);
  int left = grid.cols(), right = -1;
  for (int row = std::max(rows.first, 0); row <= std::min(rows.second, grid.rows() - 1); ++row) {
    for (int col = std::max(run.first_col, 0); col <= std::min(run.last_col, grid.cols() - 1); ++col) {
      const CellIndex cell = grid.index(col, row);
      if (!cell_wanted(cell, coverage, area)) continue;
      if (skip && std::binary_search(skip->begin(), skip->end(), cell)) continue;
      left = std::min(left, col);
      right = std::max(right, col);
    }
  }
  if (right < 0) return {};
  std::vector<CellIndex> out[2];
  double distance[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  for (int side = 0; side < 2; ++side) {
    const int col = side == 0 ? left : right;
    for (int row = std::max(rows.first, 0); row <= std::min(rows.second, grid.rows() - 1); ++row) {
      const CellIndex cell = grid.index(col, row);
      if (!cell_wanted(cell, coverage, area)) continue;
      if (skip && std::binary_search(skip->begin(), skip->end(), cell)) continue;
      const Vec2 offset = lanes.aim(cell) - from;
      distance[side] = std::min(distance[side], std::hypot(offset.x(), kLaneChangeCost * offset.y()));
      out[side].push_back(cell);
    }
  }
  return distance[1] < distance[0] ? out[1] : out[0];
}

}  // namespace

std::vector<CellIndex> nearest_uncovered(const Grid& grid, const Lanes& lanes, const CoverageReplica& coverage,
                                         const SearchArea& area, const Vec2& from, double tolerance,
                                         const std::vector<CellIndex>* skip) {
  // Skips the scan of the whole grid, which a robot that waits (or holds still at the
  // end) would otherwise repeat every step.
  if (!any_wanted(grid, coverage, area)) return {};
  if (area.first_run && lanes.enabled()) {
    // The run of the sweep order first, entered at the nearer of its two ends so that
    // it is swept in one pass; all lanes once its cells are out of reach.
    auto in_run = lane_end(grid, lanes, coverage, area, from, skip, *area.first_run);
    if (!in_run.empty()) return in_run;
  }
  return nearest_wanted(grid, lanes, coverage, area, from, tolerance, skip);
}

Vec2 obstacle_push(const std::vector<Vec2>& hits, const Vec2& position, const FieldSpec& field, double range,
                   double clearance, double max_speed) {
  Vec2 push = obstacle_repulsion(hits, range, clearance, max_speed);
  const double speed = push.norm();
  if (speed < 1e-12) return push;
  const Vec2 next = position + push;
  bool slid = false;
  if ((next.x() < 0.0 && push.x() < 0.0) || (next.x() > field.width && push.x() > 0.0)) push.x() = 0.0, slid = true;
  if ((next.y() < 0.0 && push.y() < 0.0) || (next.y() > field.height && push.y() > 0.0)) push.y() = 0.0, slid = true;
  if (slid && push.norm() > 1e-12) push *= speed / push.norm();
  return push;
}

Vec2 apply_limits(Vec2 velocity, const ControllerInput& in, const Grid& grid) {
  // Obstacles push from half the sensing range in (cells beside them stay reachable).
  velocity += obstacle_push(in.obstacle_offsets, in.pose.position, grid.field(), 0.5 * grid.sensing_range(),
                            in.obstacle_clearance, in.max_speed);
  const double speed = velocity.norm();
  if (speed > in.max_speed) velocity *= in.max_speed / speed;
  // Trapping a moving target: the robots around it move with it, so the half-gap rule
  // between ring-mates holds in its moving frame (in the field frame it would hold back
  // every robot that follows a ring-mate, and the ring would bunch up behind the target).
  // Every other robot, obstacles and target bodies (which carry their own motion) are
  // kept clear of in the field's frame. A plane for velocity v in a frame moving at f,
  // (v - f) . u <= a, is the field-frame plane v . u <= a + f . u.
  const Vec2 frame = in.trap ? in.trap->frame_velocity : Vec2(0.0, 0.0);
  std::vector<ClearancePlane> planes;
  for (const auto& r : in.robots) {
    ClearancePlane* plane = add_half_gap_plane(planes, r.offset, in.robot_clearance);
    if (plane && r.ring_mate) plane->allowed += frame.dot(plane->toward);
  }
  // Obstacle hits carry no identity to track: half the gap, or if less, the whole gap
  // less what the fastest obstacle of the mission closes in a step.
  const std::size_t first_obstacle = planes.size();
  add_half_gap_planes(planes, in.obstacle_offsets, in.obstacle_clearance);
  for (std::size_t i = first_obstacle; i < planes.size(); ++i) {
    const double gap = 2.0 * planes[i].allowed;  // d - clearance
    planes[i].allowed = std::min(planes[i].allowed, gap - in.obstacle_speed_limit);
  }
  add_moving_body_planes(planes, in.target_bodies, in.target_clearance, in.target_speed_limit);
  return keep_clearance(velocity, planes);
}

Vec2 RandomRoam::step(const ControllerInput& in, const FieldSpec& field, double tumble_probability, RandomStream& rng) {
  auto leaves = [&](const Vec2& h) {
    const Vec2 next = in.pose.position + h * in.max_speed;
    return next.x() < 0.0 || next.y() < 0.0 || next.x() > field.width || next.y() > field.height;
  };
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  bool turn = heading_.squaredNorm() == 0.0 || unit(rng) < tumble_probability || leaves(heading_);
  for (int tries = 0; turn && tries < 32; ++tries) {
    const double a = angle(rng);
    heading_ = Vec2(std::cos(a), std::sin(a));
    turn = leaves(heading_);
  }
  return heading_ * in.max_speed;
}

Vec2 approach_ring(const TrapGoal& goal, const Vec2& position, double max_speed) {
  const Vec2 from_target = position - goal.target;
  const double d = from_target.norm();
  const Vec2 outward = d > 1e-12 ? Vec2(from_target / d) : Vec2(1.0, 0.0);
  Vec2 velocity = goal.target + outward * goal.ring_radius - position + goal.target_velocity;
  const double speed = velocity.norm();
  if (speed > max_speed) velocity *= max_speed / speed;
  return velocity;
}

}  // namespace swarm
