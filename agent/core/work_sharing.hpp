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

/// Greedy makespan balancing: robots whose cell is done are taken in id order; each
/// joins the cell with the largest remaining work per worker, remaining / (1 + helpers),
/// among the cells it can reach (travel distance / speed) before that work is done.
/// The cell a robot helped at the previous exchange counts `stickiness` times its load,
/// so helpers do not swap cells back and forth.
/// @param cells one entry per robot (its Voronoi cell)
/// @param positions robot positions (m); a robot with no known position is not assigned
/// @param speed distance (m) a robot moves per step
/// @param previous the assignment of the previous exchange (may be empty)
HelpAssignment assign_help(const std::vector<CellWork>& cells, const std::vector<std::optional<Vec2>>& positions,
                           double speed, const HelpAssignment& previous, double stickiness = 1.5);

}  // namespace swarm
