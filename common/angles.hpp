#pragma once
/// Angles (rad).
#include <numbers>

namespace swarm {

/// The angle `a` (rad) wrapped into (-pi, pi]; for angles within a few turns of it, such
/// as the difference of two bearings plus noise.
inline double wrap_angle(double a) {
  while (a > std::numbers::pi) a -= 2.0 * std::numbers::pi;
  while (a <= -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}

}  // namespace swarm
