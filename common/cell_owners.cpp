#include "common/cell_owners.hpp"

#include <stdexcept>

namespace swarm {

std::optional<RobotId> nearest_site(const std::vector<Vec2>& sites, const Vec2& p, const std::vector<bool>* excluded) {
  std::optional<RobotId> best;
  double best_d2 = 0.0;
  for (std::size_t i = 0; i < sites.size(); ++i) {
    if (excluded && (*excluded)[i]) continue;
    const double d2 = (sites[i] - p).squaredNorm();
    if (!best || d2 < best_d2) {
      best = static_cast<RobotId>(i);
      best_d2 = d2;
    }
  }
  return best;
}

std::vector<RobotId> nearest_site_of_cells(const Grid& grid, const std::vector<Vec2>& sites) {
  if (sites.empty()) throw std::invalid_argument("voronoi: no sites");
  std::vector<RobotId> owner(static_cast<std::size_t>(grid.cell_count()));
  for (CellIndex c = 0; c < static_cast<CellIndex>(grid.cell_count()); ++c) owner[c] = *nearest_site(sites, grid.centre(c));
  return owner;
}

bool hand_over_cells(std::vector<RobotId>& owner, const Grid& grid, const std::vector<Vec2>& sites, RobotId from,
                     const std::vector<bool>& excluded) {
  bool changed = false;
  for (CellIndex c = 0; c < static_cast<CellIndex>(owner.size()); ++c) {
    if (owner[c] != from) continue;
    const auto to = nearest_site(sites, grid.centre(c), &excluded);
    if (!to) return changed;  // nobody left
    owner[c] = *to;
    changed = true;
  }
  return changed;
}

}  // namespace swarm
