#pragma once
/// Geometry of the obstacles the world simulates: circles and convex polygons, with the
/// distance, containment and ray tests that sensing, free cells and contacts need.
/// Free functions over plain shapes (m, mission frame).
#include <cstdint>
#include <optional>
#include <vector>

#include "common/messages.hpp"
#include "common/types.hpp"

namespace swarm {

/// A circle or a convex polygon (vertices counter-clockwise, at least 3). `centre` is the
/// circle's centre; a polygon's vertices are absolute.
struct Shape {
  enum class Kind { kCircle, kPolygon };
  Kind kind = Kind::kCircle;
  Vec2 centre{0.0, 0.0};
  double radius = 0.0;
  std::vector<Vec2> vertices;

  static Shape circle(const Vec2& centre, double radius);
  /// @throws std::invalid_argument if the polygon has fewer than 3 vertices, is not convex
  /// or is not counter-clockwise (a zero-area polygon included)
  static Shape polygon(std::vector<Vec2> vertices);
  /// The same shape moved by `offset` (m).
  Shape translated(const Vec2& offset) const;
};

/// Squared distance (m^2) from `p` to the segment a -> b.
double squared_distance_to_segment(const Vec2& p, const Vec2& a, const Vec2& b);

/// Smallest distance (m) between two points that move linearly over the same interval,
/// one from `a_from` to `a_to`, the other from `b_from` to `b_to` (two robots, or a robot
/// and a target, during one step): the distance of the origin to the segment that their
/// relative position sweeps. Contacts and sensing "within the step" use it, so two bodies
/// that pass through each other between step ends are not missed.
double closest_approach(const Vec2& a_from, const Vec2& a_to, const Vec2& b_from, const Vec2& b_to);

/// closest_approach, and when: the fraction (0..1) of the interval at which it happens.
struct Approach {
  double fraction = 0.0;
  double distance = 0.0;
};
Approach closest_approach_at(const Vec2& a_from, const Vec2& a_to, const Vec2& b_from, const Vec2& b_to);

/// True when `p` lies inside the shape or on its boundary.
bool contains(const Shape& s, const Vec2& p);

/// Distance (m) from `p` to the shape: 0 inside, else to the nearest boundary point.
double distance_to(const Shape& s, const Vec2& p);

/// Distance (m) along the ray from `origin` in the unit direction `dir` to the first
/// boundary point of the shape, or nothing when the ray misses it. 0 when the origin is
/// inside.
std::optional<double> ray_hit(const Shape& s, const Vec2& origin, const Vec2& dir);

/// Range noise of a proximity ring: Gaussian, standard deviation `sigma` (m), drawn from
/// a counter-based stream keyed by `key` and the ray index, so a reading does not depend
/// on the order in which robots are sensed (lockstep determinism).
struct RayNoise {
  double sigma = 0.0;
  std::uint64_t key = 0;
};

/// A ring of `rays` proximity rays from `pose`, ray k at bearing 2 pi k / rays from the
/// heading (wrapped into (-pi, pi]): the rays whose nearest hit on any shape lies within
/// `range` (m), with that distance plus the noise (clamped into [0, range]).
std::vector<ObstacleReading> ray_ring(const std::vector<Shape>& shapes, const Pose2& pose, int rays, double range,
                                      const RayNoise& noise = {});

}  // namespace swarm
