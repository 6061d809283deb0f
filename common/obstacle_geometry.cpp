#include "common/obstacle_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace swarm {
namespace {

/// splitmix64: a counter-based generator step.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// Uniform in (0, 1) from a 64-bit word.
double unit(std::uint64_t x) { return (static_cast<double>(x >> 11) + 0.5) / 9007199254740992.0; }

/// A standard normal draw for ray `k` of the stream `key` (Box-Muller).
double normal(std::uint64_t key, int k) {
  const std::uint64_t a = mix(key ^ mix(static_cast<std::uint64_t>(k) * 2 + 1));
  const double u1 = unit(a);
  const double u2 = unit(mix(a));
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

}  // namespace

double squared_distance_to_segment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).squaredNorm();
}

Approach closest_approach_at(const Vec2& a_from, const Vec2& a_to, const Vec2& b_from, const Vec2& b_to) {
  const Vec2 start = b_from - a_from;
  const Vec2 end = b_to - a_to;
  // The relative position moves linearly from `start` to `end`.
  const Vec2 d = end - start;
  const double t = d.squaredNorm() > 0.0 ? std::clamp(-start.dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
  return Approach{t, (start + t * d).norm()};
}

double closest_approach(const Vec2& a_from, const Vec2& a_to, const Vec2& b_from, const Vec2& b_to) {
  return closest_approach_at(a_from, a_to, b_from, b_to).distance;
}

Shape Shape::circle(const Vec2& centre, double radius) {
  if (!(radius > 0.0)) throw std::invalid_argument("obstacle: a circle's radius must be positive");
  Shape s;
  s.kind = Kind::kCircle;
  s.centre = centre;
  s.radius = radius;
  return s;
}

Shape Shape::polygon(std::vector<Vec2> vertices) {
  const std::size_t n = vertices.size();
  if (n < 3) throw std::invalid_argument("obstacle: a polygon needs at least 3 vertices");
  double area2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = vertices[i];
    const Vec2& b = vertices[(i + 1) % n];
    const Vec2& c = vertices[(i + 2) % n];
    if (cross(b - a, c - b) <= 0.0) {
      throw std::invalid_argument("obstacle: polygon not convex and counter-clockwise at vertex " +
                                  std::to_string((i + 1) % n));
    }
    area2 += cross(a, b);
  }
  if (area2 <= 0.0) throw std::invalid_argument("obstacle: polygon not counter-clockwise");
  Shape s;
  s.kind = Kind::kPolygon;
  s.vertices = std::move(vertices);
  Vec2 sum(0.0, 0.0);
  for (const Vec2& v : s.vertices) sum += v;
  s.centre = sum / static_cast<double>(n);
  return s;
}

Shape Shape::translated(const Vec2& offset) const {
  Shape s = *this;
  s.centre += offset;
  for (Vec2& v : s.vertices) v += offset;
  return s;
}

bool contains(const Shape& s, const Vec2& p) {
  if (s.kind == Shape::Kind::kCircle) return (p - s.centre).squaredNorm() <= s.radius * s.radius;
  const std::size_t n = s.vertices.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (cross(s.vertices[(i + 1) % n] - s.vertices[i], p - s.vertices[i]) < 0.0) return false;
  }
  return true;
}

double distance_to(const Shape& s, const Vec2& p) {
  if (s.kind == Shape::Kind::kCircle) return std::max(0.0, (p - s.centre).norm() - s.radius);
  if (contains(s, p)) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  const std::size_t n = s.vertices.size();
  for (std::size_t i = 0; i < n; ++i) best = std::min(best, squared_distance_to_segment(p, s.vertices[i], s.vertices[(i + 1) % n]));
  return std::sqrt(best);
}

std::optional<double> ray_hit(const Shape& s, const Vec2& origin, const Vec2& dir) {
  if (contains(s, origin)) return 0.0;
  if (s.kind == Shape::Kind::kCircle) {
    // |origin + t dir - c|^2 = r^2, dir a unit vector: t^2 + 2 b t + k = 0.
    const Vec2 oc = origin - s.centre;
    const double b = oc.dot(dir);
    const double k = oc.squaredNorm() - s.radius * s.radius;
    const double disc = b * b - k;
    if (disc < 0.0) return std::nullopt;
    const double t = -b - std::sqrt(disc);
    if (t < 0.0) return std::nullopt;  // the circle is behind (the origin is outside it)
    return t;
  }
  // The first crossing of an edge, origin outside a convex polygon.
  std::optional<double> best;
  const std::size_t n = s.vertices.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = s.vertices[i];
    const Vec2 e = s.vertices[(i + 1) % n] - a;
    const double denom = cross(dir, e);
    if (std::abs(denom) < 1e-15) continue;  // parallel to the edge
    const Vec2 ao = a - origin;
    const double t = cross(ao, e) / denom;    // along the ray
    const double u = cross(ao, dir) / denom;  // along the edge
    if (t >= 0.0 && u >= 0.0 && u <= 1.0 && (!best || t < *best)) best = t;
  }
  return best;
}

std::vector<ObstacleReading> ray_ring(const std::vector<Shape>& shapes, const Pose2& pose, int rays, double range,
                                      const RayNoise& noise) {
  std::vector<ObstacleReading> out;
  if (shapes.empty() || rays <= 0) return out;
  for (int k = 0; k < rays; ++k) {
    double bearing = 2.0 * std::numbers::pi * k / rays;
    if (bearing > std::numbers::pi) bearing -= 2.0 * std::numbers::pi;
    const double angle = pose.heading + bearing;
    const Vec2 dir(std::cos(angle), std::sin(angle));
    std::optional<double> nearest;
    for (const Shape& s : shapes) {
      if (distance_to(s, pose.position) > range) continue;
      const auto hit = ray_hit(s, pose.position, dir);
      if (hit && (!nearest || *hit < *nearest)) nearest = hit;
    }
    if (!nearest || *nearest > range) continue;
    double measured = *nearest;
    if (noise.sigma > 0.0) measured = std::clamp(measured + noise.sigma * normal(noise.key, k), 0.0, range);
    out.push_back(ObstacleReading{bearing, measured});
  }
  return out;
}

}  // namespace swarm
