#pragma once
/// Raster points of obstacle hits as robots share them (agent/core/obstacle_map.hpp):
/// an L/8 raster over the field's frame, a point named by one 64-bit key.
#include <cmath>
#include <cstdint>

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

 private:
  double quantum_;
  std::int64_t cols_;
  std::int64_t rows_;
};

}  // namespace swarm
