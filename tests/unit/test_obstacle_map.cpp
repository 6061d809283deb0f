// Blocked cells learned from proximity readings (agent/core/obstacle_map.hpp) against the
// obstacles' true footprints.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "agent/core/obstacle_map.hpp"
#include "common/grid.hpp"
#include "common/obstacle_geometry.hpp"

namespace swarm {
namespace {

constexpr double kR = 0.8;
const double kL = kR * std::numbers::sqrt2;
constexpr int kRays = 32;
constexpr double kReach = 2.0 * kR;
constexpr double kMargin = 0.2;

/// A robot drives once around `shape` at `distance` beyond `radius` from `centre`,
/// feeding the ring's readings to the map.
ObstacleMap circle_around(const Grid& grid, const Shape& shape, const Vec2& centre, double radius) {
  ObstacleMap map(grid, kRays, kReach, kMargin);
  for (int k = 0; k < 400; ++k) {
    const double a = 2.0 * std::numbers::pi * k / 400.0;
    const Pose2 pose{centre + radius * Vec2(std::cos(a), std::sin(a)), a + std::numbers::pi / 2.0};
    map.observe(pose, ray_ring({shape}, pose, kRays, kReach));
  }
  map.update();
  return map;
}

/// Every blocked cell's centre lies inside the shape; every centre deeper than `deep`
/// inside it is blocked.
void expect_footprint(const Grid& grid, const ObstacleMap& map, const Shape& shape, double deep) {
  int blocked = 0;
  for (CellIndex c = 0; c < static_cast<CellIndex>(grid.cell_count()); ++c) {
    const Vec2 p = grid.centre(c);
    if (map.blocked(c)) {
      ++blocked;
      EXPECT_TRUE(contains(shape, p)) << "free centre (" << p.x() << ", " << p.y() << ") blocked";
    } else if (contains(shape, p)) {
      // Depth of the centre inside the shape: its distance to the boundary from inside.
      double depth = 1e9;
      for (int k = 0; k < 360; ++k) {
        const Vec2 dir(std::cos(k * std::numbers::pi / 180.0), std::sin(k * std::numbers::pi / 180.0));
        const auto hit = ray_hit(shape, p + 50.0 * dir, -dir);
        if (hit) depth = std::min(depth, 50.0 - *hit);
      }
      EXPECT_LT(depth, deep) << "centre (" << p.x() << ", " << p.y() << ") " << depth << " m deep not blocked";
    }
  }
  EXPECT_GT(blocked, 0);
}

TEST(ObstacleMap, LearnsACircleFromAllSides) {
  const Grid grid(FieldSpec{20.0, 20.0}, kL);
  const Shape disk = Shape::circle({10.0, 10.0}, 3.0);
  const ObstacleMap map = circle_around(grid, disk, {10.0, 10.0}, 3.6);
  // The hull of the hits is within a raster step of the boundary: every centre deeper
  // than the margin plus that is blocked.
  expect_footprint(grid, map, disk, kMargin + kL / 4.0);
}

TEST(ObstacleMap, LearnsAConvexPolygon) {
  const Grid grid(FieldSpec{20.0, 20.0}, kL);
  const Shape block = Shape::polygon({{12.5, 10.0}, {10.0, 12.5}, {7.5, 10.0}, {10.0, 7.5}});
  const ObstacleMap map = circle_around(grid, block, {10.0, 10.0}, 2.7);  // 0.2 m off the corners
  expect_footprint(grid, map, block, kMargin + kL);  // corners: the rays reach them at a slant
}

TEST(ObstacleMap, OneSideSeenBlocksOnlyWhatItsHitsEnclose) {
  // A robot that passed one side of a big disk blocks part of it, never free ground.
  const Grid grid(FieldSpec{30.0, 30.0}, kL);
  const Shape disk = Shape::circle({15.0, 15.0}, 6.0);
  ObstacleMap map(grid, kRays, kReach, kMargin);
  for (double x = 9.0; x <= 21.0; x += 0.5) {
    const Pose2 pose{{x, 15.0 - std::sqrt(std::max(0.0, 36.0 - (x - 15.0) * (x - 15.0))) - 0.6}, 0.0};
    map.observe(pose, ray_ring({disk}, pose, kRays, kReach));
  }
  map.update();
  int blocked = 0;
  for (CellIndex c = 0; c < static_cast<CellIndex>(grid.cell_count()); ++c) {
    if (!map.blocked(c)) continue;
    ++blocked;
    EXPECT_TRUE(contains(disk, grid.centre(c)));
    EXPECT_LT(grid.centre(c).y(), 15.0);  // only the near half
  }
  EXPECT_GT(blocked, 0);
}

TEST(ObstacleMap, AnObstacleThatMovedAwayLeavesNothingBlockedOnceSeenFree) {
  // Learned from all sides, then the obstacle moves far away: on the next round the rays
  // pass the probes behind the old hits, and the cells are free again.
  const Grid grid(FieldSpec{30.0, 20.0}, kL);
  ObstacleMap map(grid, kRays, kReach, kMargin);
  auto orbit = [&](const Shape& shape) {
    for (int k = 0; k < 400; ++k) {
      const double a = 2.0 * std::numbers::pi * k / 400.0;
      const Pose2 pose{Vec2(10.0, 10.0) + 3.6 * Vec2(std::cos(a), std::sin(a)), a + std::numbers::pi / 2.0};
      map.observe(pose, ray_ring({shape}, pose, kRays, kReach));
    }
    map.update();
  };
  orbit(Shape::circle({10.0, 10.0}, 3.0));
  ASSERT_FALSE(map.blocked_cells().empty());
  const Shape moved = Shape::circle({25.0, 10.0}, 3.0);  // out of the rays' reach
  orbit(moved);
  EXPECT_TRUE(map.blocked_cells().empty());
}

TEST(ObstacleMap, HitsSharedByTheRobotsOfEachSideBlockTheWholeFootprint) {
  // Two robots each pass one half of a big disk: alone, each blocks a sliver of its own
  // half; with the other's hits, each map blocks the disk's whole inside.
  const Grid grid(FieldSpec{30.0, 30.0}, kL);
  const Shape disk = Shape::circle({15.0, 15.0}, 6.0);
  ObstacleMap south(grid, kRays, kReach, kMargin), north(grid, kRays, kReach, kMargin);
  for (int k = 0; k <= 200; ++k) {
    const double a = std::numbers::pi * k / 200.0;
    const Pose2 top{Vec2(15.0, 15.0) + 6.6 * Vec2(std::cos(a), std::sin(a)), a + std::numbers::pi / 2.0};
    const Pose2 bottom{Vec2(15.0, 15.0) + 6.6 * Vec2(std::cos(-a), std::sin(-a)), -a - std::numbers::pi / 2.0};
    north.observe(top, ray_ring({disk}, top, kRays, kReach));
    south.observe(bottom, ray_ring({disk}, bottom, kRays, kReach));
  }
  south.update();
  const std::size_t alone = south.blocked_cells().size();
  for (ObstacleMap::Key k : south.hits()) EXPECT_TRUE(north.valid_key(k));
  north.set_peer_hits(0, south.hits());
  south.set_peer_hits(1, north.hits());
  EXPECT_TRUE(south.update());
  north.update();
  EXPECT_EQ(north.blocked_cells(), south.blocked_cells());
  EXPECT_GT(2 * south.blocked_cells().size(), 3 * alone);  // the far half too
  expect_footprint(grid, south, disk, kMargin + kL / 4.0);
  EXPECT_FALSE(south.valid_key(-5));
  EXPECT_FALSE(south.valid_key((std::int64_t{1} << 40) - 1));
}

/// Feeds the readings along a polyline path (sampled every 0.25 m) to the map.
void drive(ObstacleMap& map, const std::vector<Shape>& shapes, const std::vector<Vec2>& path) {
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Vec2 d = path[i + 1] - path[i];
    const double heading = std::atan2(d.y(), d.x());
    for (double t = 0.0; t < d.norm(); t += 0.25) {
      const Pose2 pose{path[i] + t / d.norm() * d, heading};
      map.observe(pose, ray_ring(shapes, pose, kRays, kReach));
    }
  }
  map.update();
}

TEST(ObstacleMap, APocketOfTouchingBarsIsFreeOnceRobotsLookedIn) {
  // A U of three touching convex bars, open to the north: one group of hits whose convex
  // hull covers the pocket. The pocket's centres lie in front of the inner walls.
  const Grid grid(FieldSpec{30.0, 30.0}, kL);
  const std::vector<Shape> u = {Shape::polygon({{10.0, 10.0}, {11.0, 10.0}, {11.0, 20.0}, {10.0, 20.0}}),
                                Shape::polygon({{19.0, 10.0}, {20.0, 10.0}, {20.0, 20.0}, {19.0, 20.0}}),
                                Shape::polygon({{10.0, 8.5}, {20.0, 8.5}, {20.0, 10.0}, {10.0, 10.0}})};
  auto in_u = [&](const Vec2& p) { return contains(u[0], p) || contains(u[1], p) || contains(u[2], p); };
  auto in_pocket = [](const Vec2& p) { return p.x() > 11.0 && p.x() < 19.0 && p.y() > 10.0 && p.y() < 20.0; };
  ObstacleMap map(grid, kRays, kReach, kMargin);
  // Round the outside, in at the mouth, a sweep of the pocket and out.
  std::vector<Vec2> path = {{11.6, 20.6}, {9.4, 20.6}, {9.4, 7.9}, {20.6, 7.9}, {20.6, 20.6}, {18.4, 20.6}};
  for (int row = 0; row <= 8; ++row) {  // y from 19.4 down to 10.6
    const double y = 19.4 - 1.1 * row;
    path.push_back({row % 2 ? 11.6 : 18.4, y});
    path.push_back({row % 2 ? 18.4 : 11.6, y});
  }
  drive(map, u, path);
  int blocked = 0, pocket = 0;
  for (CellIndex c = 0; c < static_cast<CellIndex>(grid.cell_count()); ++c) {
    const Vec2 p = grid.centre(c);
    if (in_pocket(p)) ++pocket;
    if (!map.blocked(c)) continue;
    ++blocked;
    EXPECT_TRUE(in_u(p)) << "free centre (" << p.x() << ", " << p.y() << ") blocked";
  }
  EXPECT_GT(pocket, 50);
  // The bottom bar (1.5 m thick) has centres deeper than the margin.
  EXPECT_GT(blocked, 0);
}

TEST(ObstacleMap, WithALifetimeHitsNotSeenAgainExpire) {
  // A robot that saw an obstacle and drove off beyond its rays: without a lifetime the
  // hits (and blocked cells) stay; with one they go once not seen for that long.
  const Grid grid(FieldSpec{30.0, 20.0}, kL);
  const Shape disk = Shape::circle({10.0, 10.0}, 3.0);
  for (const Step lifetime : {Step{0}, Step{50}}) {
    ObstacleMap map(grid, kRays, kReach, kMargin);
    map.set_hit_lifetime(lifetime);
    for (int k = 0; k < 400; ++k) {
      const double a = 2.0 * std::numbers::pi * k / 400.0;
      const Pose2 pose{Vec2(10.0, 10.0) + 3.6 * Vec2(std::cos(a), std::sin(a)), a + std::numbers::pi / 2.0};
      map.observe(pose, ray_ring({disk}, pose, kRays, kReach), static_cast<Step>(k / 10));  // steps 0..39
    }
    map.update();
    ASSERT_FALSE(map.blocked_cells().empty());
    const Pose2 away{Vec2(25.0, 10.0), 0.0};
    map.observe(away, ray_ring({disk}, away, kRays, kReach), 60);
    map.update();
    EXPECT_FALSE(map.blocked_cells().empty()) << "within the lifetime of the last hits seen";
    map.observe(away, ray_ring({disk}, away, kRays, kReach), 100);
    map.update();
    EXPECT_EQ(map.blocked_cells().empty(), lifetime > 0) << "lifetime " << lifetime;
    EXPECT_EQ(map.hits().empty(), lifetime > 0);
  }
}

TEST(ObstacleMap, BadParametersAreRejected) {
  const Grid grid(FieldSpec{5.0, 5.0}, kL);
  EXPECT_THROW(ObstacleMap(grid, 0, kReach, kMargin), std::invalid_argument);
  EXPECT_THROW(ObstacleMap(grid, kRays, 0.0, kMargin), std::invalid_argument);
  EXPECT_THROW(ObstacleMap(grid, kRays, kReach, -1.0), std::invalid_argument);
}

}  // namespace
}  // namespace swarm
