#pragma once
/// Work sharing once a robot's own Voronoi cell is covered (paper Algorithm 1, line 10,
/// "search in other cells"), done so that the swarm finishes sooner: every robot with
/// nothing left in its own cell joins the cell that would finish last, if it can get
/// there while work is left. Every agent computes the same answer from the same inputs
/// (the replicas are equal after each exchange), so no coordinator is needed.
#include <optional>
#include <vector>

#include "common/types.hpp"

namespace swarm {

/// What the assignment needs to know about one Voronoi cell (owned by robot j).
struct CellWork {
  /// Uncovered grid cells left in the cell.
  int remaining = 0;
  /// Centroid (m) of those uncovered grid cells.
  Vec2 centroid{0.0, 0.0};
};

struct HelpAssignment {
  /// For each robot: the owner id of the cell it works in (its own while it has work),
  /// or -1 when no cell needs it (it then goes for the nearest uncovered cell).
  std::vector<int> works_in;
};

/// How the assignment weighs work against travel.
struct HelpCosts {
  /// Distance (m) a robot moves per step.
  double speed = 1.0;
  /// Grid cells one robot covers per step while it sweeps (about w / sqrt(2) on lanes).
  double cells_per_step = 1.0;
  /// A robot joins a cell only if the steps of work it would find there are at least this
  /// many times its travel steps (1: any gain at all). Travel crosses covered ground and
  /// re-covers about 1.4 cells per step, so a larger value trades steps for fewer
  /// re-covered cells.
  double min_work_per_travel = 1.0;
  /// The cell a robot helped at the previous exchange counts this many times its gain, so
  /// helpers do not swap cells back and forth.
  double stickiness = 1.5;
};

/// Greedy makespan balancing: robots whose cell is done are taken in id order; each
/// joins the cell with the largest remaining work per worker, remaining / (1 + helpers),
/// among the cells where it would find enough work on arrival (HelpCosts).
/// @param cells one entry per robot (its Voronoi cell)
/// @param positions robot positions (m); a robot with no known position is not assigned
/// @param previous the assignment of the previous exchange (may be empty)
/// @param busy robots doing something else (trapping): they neither work their own cell
///        nor help, so their cells are left to the others (empty: nobody is busy)
HelpAssignment assign_help(const std::vector<CellWork>& cells, const std::vector<std::optional<Vec2>>& positions,
                           const HelpCosts& costs, const HelpAssignment& previous,
                           const std::vector<bool>& busy = {});

}  // namespace swarm
