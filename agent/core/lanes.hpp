#pragma once
/// Sweep lanes: a way to sense more than one grid cell per step without leaving area
/// unsensed.
///
/// Steering from cell centre to cell centre gains at most one cell per step of L. The
/// field is instead cut into horizontal lanes of height h = 4L/3 (= 1.886 R with
/// L = sqrt(2) R), with centre lines at y_k = (k + 1/2) h. A robot that drives along a
/// lane line senses a strip 2R > h high, so the strips of all lanes tile the field; a
/// step of L along a line reaches 4/3 cell centres on average instead of one. Each cell
/// belongs to the lane whose band holds its centre, and the robot aims at the cell's
/// column on that lane's line.
///
/// The height is fixed by the grid, not free: with h = 4L/3 and this phase the rows fall
/// into lanes in the pattern 1, 2, 1 (rows 4j | 4j+1, 4j+2 | 4j+3), every row centre lies
/// within 0.71 R of its own lane's line and at least 1.18 R from every other line. So no
/// centre is within R of two lane lines: strips overlap only between rows, and the
/// overlap makes no cell visited twice (a uniform lane height of about 1.9 R drifts
/// against the rows and puts whole rows into the overlap of two strips). At the top
/// edge the last lane is split into one-row lanes if needed, the top one raised so that
/// its strip reaches the edge.
///
/// A cell centre that comes within R of a robot off its own lane line (on a neighbouring
/// lane, or while travelling) has not had its lane's strip sensed around it, so the agent
/// does not count it (LaneSweep): the lane is still swept there later. The world's
/// ground truth still counts every centre (docs/spec.md), and area_sensed_pct shows whether the
/// area was really sensed.
#include <algorithm>
#include <cmath>
#include <vector>

#include "common/grid.hpp"
#include "common/types.hpp"

namespace swarm {

/// From `p` (m) to the nearer of the two ends of a lane's stretch whose cells' centres
/// span x_min..x_max and y_min..y_max (m): where a sweep of it begins. The rows' span
/// counts from p, so a point level with the stretch is as far as its x is from the end.
/// The sweep plan orders the pieces of a region by it, and the balance counts the trip
/// to a region's first or last band by it, so both agree on where a sweep begins.
inline double distance_to_nearer_end(double x_min, double x_max, double y_min, double y_max, const Vec2& p) {
  const double dy = std::max({0.0, y_min - p.y(), p.y() - y_max});
  return std::min(std::hypot(x_min - p.x(), dy), std::hypot(x_max - p.x(), dy));
}

class Lanes {
 public:
  /// @param enabled false: no lanes, steer to cell centres (the paper's rule)
  /// @param range sensing range R (m)
  /// @throws std::invalid_argument if the grid's cell length is not sqrt(2) R, for which
  ///         the lane height is made (docs/spec.md)
  Lanes(const Grid& grid, bool enabled, double range);

  bool enabled() const { return !spans_.empty(); }
  int count() const { return static_cast<int>(spans_.size()); }
  /// Lane height h (m).
  double height() const { return height_; }
  /// Lane whose band holds the cell's centre.
  int lane_of(CellIndex cell) const;
  /// y (m) of a lane's centre line.
  double line(int lane) const { return spans_[lane].line; }
  /// Where a robot steers to cover `cell`: its column on its lane's line, or its centre
  /// without lanes.
  Vec2 aim(CellIndex cell) const;
  /// True when a robot at `p` senses `cell` from its lane line: within the strips'
  /// overlap, R - h/2, of the line (what LaneSweep counts).
  bool on_lane(const Vec2& p, CellIndex cell) const;
  /// True when a robot at `p` is within `distance` (m) of the line of `cell`'s lane.
  bool near_line(const Vec2& p, CellIndex cell, double distance) const;
  /// How far (m) short of a column's edge a sweep along a lane line ends (and starts) when
  /// another column of the lane lies beyond: s with R - L/2 < s <= sqrt(R^2 - h^2/4), the
  /// middle of that interval. The disk at the end does not reach the centre of the column
  /// beyond (at L/2 + s > R), and the lane's band of height h is still sensed up to
  /// sqrt(R^2 - h^2/4) - s >= 0 past the edge, so it meets the strip of a sweep that
  /// ends there from the other side without a cell visited twice.
  double end_inset() const { return end_inset_; }
  /// How far (m) short of the field's left or right edge a sweep along `lane` ends: as
  /// far as end_inset, and the strip still reaches the edge, from the middle between the
  /// lane's line and the line below (or the bottom edge) to that above (or the top edge):
  /// less than end_inset for a lane with more than h / 2 of field on one side (a top
  /// lane raised to H - R). Stopping there rather than at the edge saves a quarter metre
  /// at each end of a lane on the field's edge.
  double edge_inset(int lane) const { return edge_inset_[lane]; }
  /// Rows (inclusive) whose centres lie in a lane's band; empty range if first > last.
  std::pair<int, int> rows(int lane) const { return {spans_[lane].first_row, spans_[lane].last_row}; }

 private:
  struct Span {
    int first_row;
    int last_row;
    double line;  ///< y (m)
  };
  static std::vector<Span> pattern(int rows, double l, double h);
  static void reach_top(std::vector<Span>& spans, int rows, double l, double h, double top, double range);

  const Grid* grid_;
  std::vector<Span> spans_;
  std::vector<int> lane_of_row_;
  double height_ = 0.0;
  /// Off-line distance (m) that still counts as on the lane: the strips' overlap.
  double tolerance_ = 0.0;
  double end_inset_ = 0.0;
  std::vector<double> edge_inset_;
};

/// Like DiskSweep (common/disk_sweep.hpp), but a cell counts only while the robot is on
/// the cell's lane line: the visit is the moment the disk, on that line, newly contains
/// the cell's centre. Without lanes it counts the visits of DiskSweep.
class LaneSweep {
 public:
  /// @param radius the disk's radius (m): R, or less where the pose is uncertain
  /// @param sensing_range R (m): the world samples a path R/2 apart, and so does the
  ///        sweep, whatever its radius, so that its samples are the world's where the
  ///        two paths are as long
  LaneSweep(const Grid& grid, const Lanes& lanes, double radius, double sensing_range)
      : grid_(&grid), lanes_(&lanes), radius_(radius), sample_spacing_(kSweepSampleShare * sensing_range) {}
  /// A new radius (m) from now on: a cell already counted stays counted while inside.
  void set_radius(double radius) { radius_ = radius; }
  double radius() const { return radius_; }

  /// Places the disk at `p` (start of a run). @returns the counted cells.
  const std::vector<CellIndex>& place(const Vec2& p);
  /// Puts the disk at `p` without a path to it (a lost frame between): counts the cells
  /// it contains there that it did not contain before. @returns the counted cells.
  const std::vector<CellIndex>& jump(const Vec2& p);
  /// Moves the disk along from -> to, at the samples of DiskSweep::move.
  /// @returns the counted cells.
  const std::vector<CellIndex>& move(const Vec2& from, const Vec2& to);

 private:
  void sample(const Vec2& p);

  const Grid* grid_;
  const Lanes* lanes_;
  double radius_;
  double sample_spacing_;  ///< m
  /// Cells inside the disk that were counted since they last entered it (sorted).
  std::vector<CellIndex> counted_inside_;
  std::vector<CellIndex> scratch_;
  std::vector<CellIndex> next_;
  std::vector<CellIndex> visits_;
};

}  // namespace swarm
