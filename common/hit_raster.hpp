#pragma once
/// Raster points of obstacle hits as robots share them (agent/core/obstacle_map.hpp):
/// an L/8 raster over the field's frame, a point named by one 64-bit key, and a hit by
/// its point and the sector of the direction back to the robot that saw it.
#include <cmath>
#include <cstdint>
#include <numbers>

#include "common/types.hpp"

namespace swarm {

class HitRaster {
 public:
  using Key = std::int64_t;
  /// @param quantum raster step (m); @param width, height the field (m)
  HitRaster(double quantum, double width, double height)
      : quantum_(quantum), cols_(static_cast<std::int64_t>(std::ceil(width / quantum))),
        rows_(static_cast<std::int64_t>(std::ceil(height / quantum))) {}

  double quantum() const { return quantum_; }
  /// (ix + 2^19) 2^20 + (iy + 2^19) for the raster indices ix, iy of `p`.
  Key key_of(const Vec2& p) const {
    const auto ix = static_cast<std::int64_t>(std::floor(p.x() / quantum_));
    const auto iy = static_cast<std::int64_t>(std::floor(p.y() / quantum_));
    return (ix + kSpan / 2) * kSpan + (iy + kSpan / 2);
  }
  /// Centre (m) of the raster point `k`.
  Vec2 point_of(Key k) const {
    return {(static_cast<double>(k / kSpan - kSpan / 2) + 0.5) * quantum_,
            (static_cast<double>(k % kSpan - kSpan / 2) + 0.5) * quantum_};
  }
  /// The key names a raster point of the field, or within a raster step of its edges.
  bool valid(Key k) const {
    if (k < 0) return false;
    const std::int64_t ix = k / kSpan - kSpan / 2;
    const std::int64_t iy = k % kSpan - kSpan / 2;
    return ix >= -1 && iy >= -1 && ix <= cols_ && iy <= rows_;
  }
  /// Offset of the key one raster step along x.
  static constexpr Key kSpan = Key{1} << 20;

  /// A hit: point key * kSectors + the sector (of kSectors, counter-clockwise from the
  /// x axis) of `facing`, the direction (rad) from the hit back to the robot.
  static constexpr int kSectors = 16;
  static Key hit_key(Key point, double facing) {
    const double turns = facing / (2.0 * std::numbers::pi);
    const auto sector = static_cast<std::int64_t>(std::lround((turns - std::floor(turns)) * kSectors)) % kSectors;
    return point * kSectors + sector;
  }
  static Key point_of_hit(Key hit) { return hit / kSectors; }
  /// The unit vector of the hit's sector.
  static Vec2 facing_of(Key hit) {
    const double angle = 2.0 * std::numbers::pi * static_cast<double>(hit % kSectors) / kSectors;
    return {std::cos(angle), std::sin(angle)};
  }
  /// The key names a hit at a valid() point.
  bool valid_hit(Key hit) const { return hit >= 0 && valid(point_of_hit(hit)); }

 private:
  double quantum_;
  std::int64_t cols_;
  std::int64_t rows_;
};

}  // namespace swarm
