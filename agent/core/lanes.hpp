#pragma once
/// Sweep lanes: a way to sense more than one grid cell per step without leaving area
/// unsensed.
///
/// Steering from cell centre to cell centre gains at most one cell per step of L. The
/// field is instead cut into K horizontal lanes of equal height h = H / K <= w R
/// (w = BcParams::lane_width_r <= 2), with centre lines at y_k = (k + 1/2) h. A robot
/// that drives along a lane line senses a strip 2R >= h high, so the strips of all lanes
/// tile the field; a step of L along a line reaches the centres of about w / sqrt(2)
/// cells instead of one. Each cell belongs to the lane whose band holds its centre, and
/// the robot aims at the cell's column on that lane's line (within R of the centre, since
/// h / 2 < R).
///
/// A cell centre that comes within R of a robot off its own lane line (on a neighbouring
/// lane, or while travelling) has not had its lane's strip sensed around it, so the agent
/// does not count it (LaneSweep): the lane is still swept there later. The world's
/// ground truth still counts every centre (SPEC.md), and area_sensed_pct shows whether the
/// area was really sensed.
#include <vector>

#include "common/grid.hpp"
#include "common/types.hpp"

namespace swarm {

class Lanes {
 public:
  /// @param width_r lane height as a multiple of R (0: no lanes, steer to cell centres)
  /// @param range sensing range R (m)
  /// @throws std::invalid_argument if width_r is negative or above 2 (strips would not meet)
  Lanes(const Grid& grid, double width_r, double range);

  bool enabled() const { return count_ > 0; }
  int count() const { return count_; }
  /// Lane height h (m).
  double height() const { return height_; }
  /// Lane whose band holds the cell's centre.
  int lane_of(CellIndex cell) const;
  /// y (m) of a lane's centre line.
  double line(int lane) const { return (lane + 0.5) * height_; }
  /// Where a robot steers to cover `cell`: its column on its lane's line, or its centre
  /// without lanes.
  Vec2 aim(CellIndex cell) const;
  /// True when a robot at `p` senses `cell` from its lane line: within the strips'
  /// overlap, R - h/2, of the line (what LaneSweep counts).
  bool on_lane(const Vec2& p, CellIndex cell) const;
  /// True when a robot at `p` is within `distance` (m) of the line of `cell`'s lane.
  bool near_line(const Vec2& p, CellIndex cell, double distance) const;
  /// Rows (inclusive) whose centres lie in a lane's band; empty range if first > last.
  std::pair<int, int> rows(int lane) const;

 private:
  const Grid* grid_;
  int count_ = 0;
  double height_ = 0.0;
  /// Off-line distance (m) that still counts as on the lane: the strips' overlap.
  double tolerance_ = 0.0;
};

/// Like DiskSweep (common/disk_sweep.hpp), but a cell counts only while the robot is on
/// the cell's lane line: the visit is the moment the disk, on that line, newly contains
/// the cell's centre. Without lanes it counts the visits of DiskSweep.
class LaneSweep {
 public:
  LaneSweep(const Grid& grid, const Lanes& lanes, double radius) : grid_(&grid), lanes_(&lanes), radius_(radius) {}

  /// Places the disk at `p` (start of a run). @returns the counted cells.
  const std::vector<CellIndex>& place(const Vec2& p);
  /// Moves the disk along from -> to, at the samples of DiskSweep::move.
  /// @returns the counted cells.
  const std::vector<CellIndex>& move(const Vec2& from, const Vec2& to);

 private:
  void sample(const Vec2& p);

  const Grid* grid_;
  const Lanes* lanes_;
  double radius_;
  /// Cells inside the disk that were counted since they last entered it (sorted).
  std::vector<CellIndex> counted_inside_;
  std::vector<CellIndex> scratch_;
  std::vector<CellIndex> next_;
  std::vector<CellIndex> visits_;
};

}  // namespace swarm
