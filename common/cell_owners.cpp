#include "common/cell_owners.hpp"

#include <algorithm>
#include <numeric>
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
  // The sites in x order: a cell's nearest site lies within |dx| <= the best distance found
  // so far, so the search walks out from the cell's x both ways and stops once dx^2 alone
  // exceeds the best squared distance. As fl(dx^2 + dy^2) >= fl(dx^2), it finds what
  // nearest_site's scan over all sites finds, ties to the lowest index included, while it
  // looks at the few sites in that band of x instead of every site: the scan of 100
  // robots' starts over 70 000 cells took each agent tens of ms at step 0.
  std::vector<std::size_t> by_x(sites.size());
  std::iota(by_x.begin(), by_x.end(), std::size_t{0});
  std::stable_sort(by_x.begin(), by_x.end(), [&](std::size_t a, std::size_t b) { return sites[a].x() < sites[b].x(); });
  std::vector<double> xs(by_x.size());
  for (std::size_t k = 0; k < by_x.size(); ++k) xs[k] = sites[by_x[k]].x();
  std::vector<RobotId> owner(static_cast<std::size_t>(grid.cell_count()));
  std::size_t previous = 0;  // the owner of the cell before: most often this one's too
  for (int row = 0; row < grid.rows(); ++row) {
    std::size_t start = 0;  // the first site at or right of the cell's x; grows along the row
    for (int col = 0; col < grid.cols(); ++col) {
      const Vec2 p = grid.centre(col, row);
      while (start < xs.size() && xs[start] < p.x()) ++start;
      // The previous owner's distance bounds the search from the start.
      std::size_t best = previous;
      double best_d2 = (sites[previous] - p).squaredNorm();
      auto nearer = [&](std::size_t k) {
        const std::size_t i = by_x[k];
        const double dx = sites[i].x() - p.x();
        if (dx * dx > best_d2) return false;  // and so is every site past it
        const double d2 = (sites[i] - p).squaredNorm();
        if (d2 < best_d2 || (d2 == best_d2 && i < best)) {
          best = i;
          best_d2 = d2;
        }
        return true;
      };
      for (std::size_t k = start; k < xs.size() && nearer(k); ++k) {
      }
      for (std::size_t k = start; k > 0 && nearer(k - 1); --k) {
      }
      owner[grid.index(col, row)] = static_cast<RobotId>(best);
      previous = best;
    }
  }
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
