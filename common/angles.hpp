#pragma once
/// Angles (rad).
#include <cmath>
#include <numbers>

#include "common/types.hpp"

namespace swarm {

/// The angle `a` (rad) wrapped into (-pi, pi]; for angles within a few turns of it, such
/// as the difference of two bearings plus noise.
inline double wrap_angle(double a) {
  while (a > std::numbers::pi) a -= 2.0 * std::numbers::pi;
  while (a <= -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}

/// `v` turned counter-clockwise by `angle` (rad).
inline Vec2 rotated(const Vec2& v, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return Vec2(c * v.x() - s * v.y(), s * v.x() + c * v.y());
}

}  // namespace swarm
