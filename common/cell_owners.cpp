#include "common/cell_owners.hpp"

#include <algorithm>
#include <limits>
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

namespace {

/// The sites that can be nearest to some point of the rectangle lo..hi (m), in index
/// order: those whose nearest point of it is no farther than the least of all sites'
/// farthest corners. The margin keeps a site that only rounding could tie, so what is
/// left out is strictly farther after rounding too.
void candidates_of_block(const std::vector<Vec2>& sites, const Vec2& lo, const Vec2& hi,
                         std::vector<double>& near_d2, std::vector<std::size_t>& candidates) {
  constexpr double kMargin = 1e-9;
  double bound = std::numeric_limits<double>::infinity();  // least farthest-corner distance^2
  near_d2.resize(sites.size());
  for (std::size_t i = 0; i < sites.size(); ++i) {
    const Vec2& s = sites[i];
    const double nx = std::max({0.0, lo.x() - s.x(), s.x() - hi.x()});
    const double ny = std::max({0.0, lo.y() - s.y(), s.y() - hi.y()});
    near_d2[i] = nx * nx + ny * ny;
    const double fx = std::max(s.x() - lo.x(), hi.x() - s.x());
    const double fy = std::max(s.y() - lo.y(), hi.y() - s.y());
    bound = std::min(bound, fx * fx + fy * fy);
  }
  const double keep = bound * (1.0 + kMargin) + kMargin;
  candidates.clear();
  for (std::size_t i = 0; i < sites.size(); ++i) {
    if (near_d2[i] <= keep) candidates.push_back(i);
  }
}

}  // namespace

std::vector<RobotId> nearest_site_of_cells(const Grid& grid, const std::vector<Vec2>& sites) {
  if (sites.empty()) throw std::invalid_argument("voronoi: no sites");
  // Block by block of kBlock x kBlock cells, each cell scanning only the block's
  // candidates (candidates_of_block) in index order as nearest_site does (strictly
  // nearer wins: ties go to the lowest index), so the answer is nearest_site's on every
  // cell. Every agent and the world compute it at step 0: for 60 random starts on E1's
  // 70 225 cells it takes 0.28 ms, against 1.7 ms for a search out from each cell's x
  // among the starts sorted by x, and 0.34 / 1.1 ms with blocks of 24 / 4 (a program
  // timing 20 calls).
  constexpr int kBlock = 16;
  std::vector<RobotId> owner(static_cast<std::size_t>(grid.cell_count()));
  std::vector<std::size_t> candidates;
  std::vector<double> near_d2;
  for (int row0 = 0; row0 < grid.rows(); row0 += kBlock) {
    const int row1 = std::min(grid.rows(), row0 + kBlock) - 1;
    for (int col0 = 0; col0 < grid.cols(); col0 += kBlock) {
      const int col1 = std::min(grid.cols(), col0 + kBlock) - 1;
      candidates_of_block(sites, grid.centre(col0, row0), grid.centre(col1, row1), near_d2, candidates);
      for (int row = row0; row <= row1; ++row) {
        for (int col = col0; col <= col1; ++col) {
          const Vec2 p = grid.centre(col, row);
          std::size_t best = candidates.front();  // never empty: the bound's own site is in
          double best_d2 = (sites[best] - p).squaredNorm();
          for (std::size_t k = 1; k < candidates.size(); ++k) {
            const double d2 = (sites[candidates[k]] - p).squaredNorm();
            if (d2 < best_d2) {
              best = candidates[k];
              best_d2 = d2;
            }
          }
          owner[grid.index(col, row)] = static_cast<RobotId>(best);
        }
      }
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
