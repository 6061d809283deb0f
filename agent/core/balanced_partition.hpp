#pragma once
/// A partition of the cells to cover among the robots, balanced by the time each needs
/// to finish (issue #23; docs/controllers.md). It is a power diagram of the robots'
/// starts: cell c goes to the robot i with the least |c - s_i|^2 - w_i, so every region
/// is the grid's share of a convex polygon. The weights w_i (m^2) are found by
/// iteration so that the estimated finishing times, the trip from the start to the
/// region plus the region's cells at the sweep's rate, come out equal. Every agent
/// computes the same answer from the same inputs (the starts and the field are known to
/// all at step 0), so no coordinator is needed. A pure function over Eigen types, in the
/// manner of assign_help (agent/core/work_sharing.hpp).
#include <optional>
#include <vector>

#include "common/types.hpp"

namespace swarm {

/// How the finishing time of a region is estimated, and how far the balance is pushed.
struct BalanceCosts {
  /// Distance (m) a robot moves per step on its way to its region.
  double speed = 1.0;
  /// Cells one robot covers per step while it sweeps its region (4/3 on lanes).
  double cells_per_step = 1.0;
  /// Iterations of the weights at most.
  int max_iterations = 400;
  /// Done once the longest finishing time is within this fraction of the shortest.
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
  /// the trip goes to the nearer of its first and last band's cells; without, to its
  /// nearest cell. (A change of band costs about a step more than the cells' rate, but
  /// counting it made E1 no faster on the tuning seeds: docs/controllers.md.)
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
/// The weights move each robot's finishing time toward the mean, a step that halves
/// when the spread stops shrinking; the result is the best partition seen. Cells
/// equidistant from two starts change hands together: starts in line with the grid's
/// diagonals balance only to a row of cells.
/// @param cells centres of the cells to cover (covered and blocked ones left out)
/// @param starts one entry per robot; std::nullopt for a robot that takes no part
/// @throws std::invalid_argument if costs.speed or costs.cells_per_step is not positive
BalancedPartition balance_partition(const std::vector<Vec2>& cells, const std::vector<std::optional<Vec2>>& starts,
                                    const BalanceCosts& costs);
/// The same for a problem with bands or base steps.
/// @throws std::invalid_argument also if the bands are not one per cell, growing with y
///         one per row, or the base steps not one per robot
BalancedPartition balance_partition(const BalanceProblem& problem, const BalanceCosts& costs);

}  // namespace swarm
