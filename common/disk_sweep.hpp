#pragma once
/// Coverage by a moving sensing disk (docs/spec.md): a robot covers a cell when the cell's
/// centre lies within R of it; a path is sampled at most R/2 apart; a visit is the
/// moment the disk newly contains a cell's centre.
#include <vector>

#include "common/grid.hpp"
#include "common/types.hpp"

namespace swarm {

/// Appends to `out` the cells whose centres lie within `radius` (m) of `p`, sorted.
void cells_in_disk(const Grid& grid, const Vec2& p, double radius, std::vector<CellIndex>& out);

/// Remembers which cell centres one robot's disk contains and turns motion into visits.
class DiskSweep {
 public:
  DiskSweep(const Grid& grid, double radius) : grid_(&grid), radius_(radius) {}

  /// Places the disk at `p` (start of a run): every contained cell is a visit.
  /// @returns the visited cells.
  const std::vector<CellIndex>& place(const Vec2& p);
  /// Moves the disk along the segment from -> to, sampled at most R/2 apart.
  /// @returns the cells newly entered along the way, in order (a cell may repeat if it
  /// is left and entered again within the segment).
  const std::vector<CellIndex>& move(const Vec2& from, const Vec2& to);
  /// Cells the disk contains now.
  const std::vector<CellIndex>& inside() const { return inside_; }

 private:
  void sample(const Vec2& p);

  const Grid* grid_;
  double radius_;
  std::vector<CellIndex> inside_;
  std::vector<CellIndex> scratch_;
  std::vector<CellIndex> visits_;
};

}  // namespace swarm
