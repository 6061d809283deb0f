#pragma once
/// Ground truth of the area a swarm has actually sensed, as opposed to the cell centres
/// docs/spec.md counts. A controller can reach every cell centre while leaving parts of the
/// field outside every sensing disk (a target there would never be seen); this measure
/// shows it. The field is sampled on a raster of points, `points_per_cell` per cell side,
/// and a point is sensed once it lies within R of a robot's path: the swept capsule of
/// each step's segment (a disk moving continuously), not only its samples.
#include <cstdint>
#include <vector>

#include "common/mission.hpp"
#include "common/obstacle_geometry.hpp"
#include "common/types.hpp"

namespace swarm {

/// Raster points per cell side for the area-sensed measure of a run: L / 8 apart.
inline constexpr double kAreaPointsPerCell = 8.0;

class AreaSensing {
 public:
  /// @param field the field (m)
  /// @param spacing distance between raster points (m), at their centres: point (i, j)
  ///   lies at ((i + 1/2) spacing, (j + 1/2) spacing); points outside the field are dropped
  /// @param radius sensing range R (m)
  /// @throws std::invalid_argument if spacing or radius is not positive
  AreaSensing(const FieldSpec& field, double spacing, double radius);

  /// Leaves the raster points inside `shape` out (a static obstacle: nothing to sense).
  void exclude(const Shape& shape);
  /// Marks every raster point within R of the segment from -> to (m, mission frame).
  void sweep(const Vec2& from, const Vec2& to);

  /// Raster points to sense (those outside static obstacles).
  std::int64_t points() const { return static_cast<std::int64_t>(sensed_.size()) - excluded_; }
  std::int64_t sensed_points() const { return sensed_count_; }
  /// Raster points not sensed yet (excluded ones are not listed) (m, mission frame), in row order, at most `max`.
  std::vector<Vec2> unsensed(std::size_t max) const;
  /// Sensed points in % of all raster points.
  double sensed_pct() const;

 private:
  double spacing_;
  double radius_;
  int cols_;
  int rows_;
  std::vector<std::uint8_t> sensed_;
  std::int64_t sensed_count_ = 0;
  std::int64_t excluded_ = 0;
};

}  // namespace swarm
