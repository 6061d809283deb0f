#pragma once
/// A partition of the cells to cover among the robots, balanced by the time each needs
/// to finish (issue #23; docs/controllers.md). It is a power diagram of the robots'
/// starts: cell c goes to the robot i with the least (c_x - s_ix)^2 + k (c_y - s_iy)^2 -
/// w_i (k: BalanceCosts::y_distance_weight), so every region is the grid's share of a
/// convex polygon (of the plain diagram with y scaled by sqrt(k)). The weights w_i (m^2) are found by
/// iteration so that the estimated finishing times, the trip from the start to the
/// region plus the region's cells at the sweep's rate, come out equal. Every agent
/// computes the same answer from the same inputs (the starts and the field are known to
/// all at step 0), so no coordinator is needed. A pure function over Eigen types, in the
/// manner of assign_help (agent/core/work_sharing.hpp).
#include <optional>
#include <vector>

#include "common/types.hpp"

namespace swarm {

/// How the sweep of a region, once the robot is there, is timed.
enum class SweepTime {
  /// Its cells at BalanceCosts::cells_per_step.
  kCells,
  /// Lane after lane (needs bands): each band's x extent at BalanceCosts::speed plus
  /// BalanceCosts::steps_per_band, and between neighbouring bands the path from the ends
  /// of one to those of the next (the mean of the two sides) at that speed. It counts
  /// what kCells misses: the changes of lane, the ends of a slanted boundary's lanes that
  /// hold one row of two, and the steps along a boundary that shifts from lane to lane.
  kLanes,
};

/// How the finishing time of a region is estimated, and how far the balance is pushed.
struct BalanceCosts {
  /// Distance (m) a robot moves per step on its way to its region, and along its lanes.
  double speed = 1.0;
  /// Cells one robot covers per step while it sweeps its region (kCells; 4/3 on lanes).
  double cells_per_step = 1.0;
  SweepTime sweep_time = SweepTime::kCells;
  /// Steps per band on top of its extent (kLanes): its last column and the partial steps
  /// at the ends of its lane. 1.3 fits E1's tuning seeds 1-30 (docs/controllers.md).
  double steps_per_band = 1.3;
  /// k in the power |x - s_x|^2 + k |y - s_y|^2 - w of a cell for a robot started at s
  /// (1: the plain power diagram). Below 1 the regions grow taller than wide, and fewer
  /// of their boundaries run nearly along the lanes, where each change of lane steps
  /// sideways along the boundary and re-covers (docs/controllers.md).
  double y_distance_weight = 1.0;
  /// Iterations of the weights at most.
  int max_iterations = 400;
  /// Done once the shortest finishing time is within this fraction of the longest.
  double tolerance = 0.01;
};

struct BalancedPartition {
  /// Per cell given: the index of the robot whose region it is, -1 if no robot takes part.
  std::vector<int> owner;
  /// Per robot: its power weight (m^2; 0 for a robot that takes no part).
  std::vector<double> weight;
  /// Per robot: the estimated steps to finish its region, trip included (0: no part, or
  /// an empty region).
  std::vector<double> finish_steps;
  /// Iterations the weights took.
  int iterations = 0;
};

/// The cells to share, and what each robot brings.
struct BalanceProblem {
  /// Centres (m) of the cells to cover, in one frame with the starts.
  std::vector<Vec2> cells;
  /// Per cell: the band (sweep lane) it is swept in, one per row of equal y and growing
  /// with y; or empty. With bands a region is swept band after band from one end, so
  /// the trip goes to the nearest of the ends of its first and last band, where that
  /// band's sweep begins (a cell of least or greatest x, the rows' span counted from the
  /// start); without, to its nearest cell. SweepTime::kLanes times the sweep band by band.
  std::vector<int> bands;
  /// One entry per robot; std::nullopt for a robot that takes no part.
  std::vector<std::optional<Vec2>> starts;
  /// Per robot: steps of work it holds already, added to its finishing time (a
  /// neighbour's remaining region when a dead robot's cells are shared); or empty.
  std::vector<double> base_steps;
};

/// The cells' estimated finishing time for one robot: the trip from `start` to the
/// nearest of `cells` at costs.speed, plus their number at costs.cells_per_step
/// (steps; 0 for no cells).
double finish_steps(const std::vector<Vec2>& cells, const Vec2& start, const BalanceCosts& costs);

/// Balances the cells (their centres, m, in one frame with the starts) among the robots.
/// Each robot's weight moves its finishing time toward the mean by a step of its own,
/// which grows while the robot stays on one side of the mean and halves when it crosses
/// (as in Rprop); with base steps, where the times cannot all meet, by one step for all,
/// taken when the times come closer on the whole and halved when not. The result is the
/// partition of least spread seen. Cells equidistant
/// from two starts change hands together: starts in line with the grid's diagonals
/// balance only to a row of cells.
/// @param cells centres of the cells to cover (covered and blocked ones left out)
/// @param starts one entry per robot; std::nullopt for a robot that takes no part
/// @throws std::invalid_argument if costs.speed, costs.cells_per_step or
///         costs.y_distance_weight is not positive, or costs.sweep_time is kLanes (it
///         needs bands)
BalancedPartition balance_partition(const std::vector<Vec2>& cells, const std::vector<std::optional<Vec2>>& starts,
                                    const BalanceCosts& costs);
/// The same for a problem with bands or base steps.
/// @throws std::invalid_argument also if the bands are not one per cell, growing with y
///         one per row, or the base steps not one per robot, or costs.sweep_time is kLanes
///         without bands
BalancedPartition balance_partition(const BalanceProblem& problem, const BalanceCosts& costs);

}  // namespace swarm
