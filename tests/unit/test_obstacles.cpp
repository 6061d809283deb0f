// Obstacle geometry and the proximity ring against analytic answers.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "world/core/obstacle_geometry.hpp"

namespace swarm {
namespace {

const Shape kSquare = Shape::polygon({{0.5, -0.6}, {1.0, -0.6}, {1.0, 0.6}, {0.5, 0.6}});

TEST(ObstacleGeometry, ContainsAndDistance) {
  const Shape c = Shape::circle({2.0, 1.0}, 0.5);
  EXPECT_TRUE(contains(c, {2.2, 1.2}));
  EXPECT_FALSE(contains(c, {2.6, 1.0}));
  EXPECT_NEAR(distance_to(c, {3.0, 1.0}), 0.5, 1e-12);
  EXPECT_EQ(distance_to(c, {2.0, 1.0}), 0.0);
  EXPECT_TRUE(contains(kSquare, {0.75, 0.0}));
  EXPECT_FALSE(contains(kSquare, {0.4, 0.0}));
  EXPECT_NEAR(distance_to(kSquare, {0.0, 0.0}), 0.5, 1e-12);               // to an edge
  EXPECT_NEAR(distance_to(kSquare, {1.3, 1.0}), std::hypot(0.3, 0.4), 1e-12);  // to a corner
}

TEST(ObstacleGeometry, PolygonMustBeConvexAndCounterClockwise) {
  EXPECT_THROW(Shape::polygon({{0, 0}, {1, 0}}), std::invalid_argument);
  EXPECT_THROW(Shape::polygon({{0, 0}, {0, 1}, {1, 1}, {1, 0}}), std::invalid_argument);  // clockwise
  EXPECT_THROW(Shape::polygon({{0, 0}, {2, 0}, {1, 0.2}, {2, 2}, {0, 2}}), std::invalid_argument);  // concave
  EXPECT_THROW(Shape::circle({0, 0}, 0.0), std::invalid_argument);
}

TEST(ObstacleGeometry, RayHitsCircleAndPolygonWhereTheyAre) {
  const Shape c = Shape::circle({1.0, 0.0}, 0.3);
  EXPECT_NEAR(*ray_hit(c, {0.0, 0.0}, {1.0, 0.0}), 0.7, 1e-12);
  const double theta = 0.2;  // t = d cos(theta) - sqrt(r^2 - d^2 sin^2(theta))
  const double expected = std::cos(theta) - std::sqrt(0.09 - std::sin(theta) * std::sin(theta));
  EXPECT_NEAR(*ray_hit(c, {0.0, 0.0}, {std::cos(theta), std::sin(theta)}), expected, 1e-12);
  EXPECT_FALSE(ray_hit(c, {0.0, 0.0}, {-1.0, 0.0}));  // behind
  EXPECT_FALSE(ray_hit(c, {0.0, 0.0}, {0.0, 1.0}));   // beside
  EXPECT_NEAR(*ray_hit(kSquare, {0.0, 0.0}, {std::cos(theta), std::sin(theta)}), 0.5 / std::cos(theta), 1e-12);
  EXPECT_FALSE(ray_hit(kSquare, {0.0, 0.0}, {0.0, -1.0}));
  EXPECT_EQ(*ray_hit(kSquare, {0.7, 0.0}, {1.0, 0.0}), 0.0);  // inside
}

TEST(ProximityRing, ReadingsInTheRobotFrameWithinRange) {
  // Robot at the origin heading +y: the square lies at bearing -pi/2 (its right).
  const Pose2 pose{{0.0, 0.0}, std::numbers::pi / 2};
  const auto readings = ray_ring({kSquare}, pose, 16, 0.8);
  ASSERT_FALSE(readings.empty());
  for (const auto& r : readings) {
    const double world_angle = pose.heading + r.bearing;
    // Every hit is on the square's near edge x = 0.5, within range.
    EXPECT_NEAR(r.range * std::cos(world_angle), 0.5, 1e-9) << r.bearing;
    EXPECT_LE(r.range, 0.8);
  }
  bool straight_right = false;
  for (const auto& r : readings) straight_right |= std::abs(r.bearing + std::numbers::pi / 2) < 1e-12;
  EXPECT_TRUE(straight_right);
  // Rays at +-pi/4 from the edge's normal reach x = 0.5 at 0.707 < 0.8; at 3 pi/8 they need
  // 1.31 m: exactly 5 of 16 rays (normal, +-pi/8, +-pi/4) read the square.
  EXPECT_EQ(readings.size(), 5u);
  EXPECT_TRUE(ray_ring({kSquare}, Pose2{{-0.5, 0.0}, 0.0}, 16, 0.8).empty());  // 1 m away
}

TEST(ProximityRing, NoiseIsDeterministicPerKeyAndBounded) {
  const Pose2 pose{{0.0, 0.0}, 0.0};
  const auto a = ray_ring({kSquare}, pose, 32, 0.8, RayNoise{0.05, 42});
  const auto b = ray_ring({kSquare}, pose, 32, 0.8, RayNoise{0.05, 42});
  const auto c = ray_ring({kSquare}, pose, 32, 0.8, RayNoise{0.05, 43});
  ASSERT_EQ(a.size(), b.size());
  bool differs = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].range, b[i].range);
    EXPECT_GE(a[i].range, 0.0);
    EXPECT_LE(a[i].range, 0.8);
    if (i < c.size()) differs |= a[i].range != c[i].range;
  }
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace swarm
