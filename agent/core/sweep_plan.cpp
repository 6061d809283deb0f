#include "agent/core/sweep_plan.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include "agent/core/lanes.hpp"

namespace swarm {
namespace {

/// Runs closer than this many empty columns are one.
constexpr int kRunGapColumns = 2;

int find(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

std::vector<LaneRun> plan_lane_runs(const Grid& grid, const LaneLayout& layout, const std::vector<std::uint8_t>& open,
                                    const Vec2& from) {
  if (open.size() != static_cast<std::size_t>(grid.cell_count())) {
    throw std::invalid_argument("plan_lane_runs: " + std::to_string(open.size()) + " cells for a grid of " +
                                std::to_string(grid.cell_count()));
  }
  if (layout.lane_of_row.size() != static_cast<std::size_t>(grid.rows())) {
    throw std::invalid_argument("plan_lane_runs: lanes for " + std::to_string(layout.lane_of_row.size()) +
                                " rows, the grid has " + std::to_string(grid.rows()));
  }
  // The runs, lane by lane from the bottom, each left to right.
  std::vector<LaneRun> runs;
  for (int lane = 0; lane < static_cast<int>(layout.rows.size()); ++lane) {
    int first = -1, last = -1;
    for (int col = 0; col < grid.cols(); ++col) {
      bool any = false;
      for (int row = layout.rows[lane].first; row <= layout.rows[lane].second; ++row) {
        any = any || open[grid.index(col, row)] != 0;
      }
      if (!any) continue;
      if (first >= 0 && col - last > kRunGapColumns) {
        runs.push_back({lane, first, last});
        first = -1;
      }
      if (first < 0) first = col;
      last = col;
    }
    if (first >= 0) runs.push_back({lane, first, last});
  }
  if (runs.empty()) return runs;
  // Pieces: runs of neighbouring lanes whose columns touch.
  std::vector<int> parent(runs.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (std::size_t a = 0; a < runs.size(); ++a) {
    for (std::size_t b = a + 1; b < runs.size() && runs[b].lane <= runs[a].lane + 1; ++b) {
      if (runs[b].lane == runs[a].lane + 1 && runs[b].first_col <= runs[a].last_col + 1 &&
          runs[a].first_col <= runs[b].last_col + 1) {
        parent[find(parent, static_cast<int>(b))] = find(parent, static_cast<int>(a));
      }
    }
  }
  std::vector<std::vector<LaneRun>> pieces;
  std::vector<int> piece_of_root(runs.size(), -1);
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const int root = find(parent, static_cast<int>(r));
    if (piece_of_root[root] < 0) {
      piece_of_root[root] = static_cast<int>(pieces.size());
      pieces.emplace_back();
    }
    pieces[piece_of_root[root]].push_back(runs[r]);  // by lane, then column
  }
  // From p to the nearer end of a run, where its sweep begins, the rows' span counted
  // from p (as balance_partition counts the trip).
  const auto distance = [&](const LaneRun& run, const Vec2& p) {
    return distance_to_nearer_end(grid.centre(grid.index(run.first_col, 0)).x(),
                                  grid.centre(grid.index(run.last_col, 0)).x(),
                                  grid.centre(grid.index(0, layout.rows[run.lane].first)).y(),
                                  grid.centre(grid.index(0, layout.rows[run.lane].second)).y(), p);
  };
  std::vector<LaneRun> order;
  std::vector<bool> used(pieces.size(), false);
  Vec2 at = from;
  for (std::size_t n = 0; n < pieces.size(); ++n) {
    // The piece whose bottom or top run is nearest, swept from that end.
    double best = std::numeric_limits<double>::infinity();
    std::size_t pick = 0;
    bool from_top = false;
    for (std::size_t p = 0; p < pieces.size(); ++p) {
      if (used[p]) continue;
      const double bottom = distance(pieces[p].front(), at);
      const double top = distance(pieces[p].back(), at);
      if (std::min(bottom, top) < best) {
        best = std::min(bottom, top);
        pick = p;
        from_top = top < bottom;
      }
    }
    used[pick] = true;
    std::vector<LaneRun> piece = pieces[pick];
    if (from_top) std::reverse(piece.begin(), piece.end());
    order.insert(order.end(), piece.begin(), piece.end());
    const LaneRun& end = piece.back();
    const int row = (layout.rows[end.lane].first + layout.rows[end.lane].second) / 2;
    at = grid.centre(grid.index((end.first_col + end.last_col) / 2, row));
  }
  return order;
}

}  // namespace swarm
