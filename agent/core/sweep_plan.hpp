#pragma once
/// The order in which a robot sweeps the cells of its region (issue #23;
/// docs/controllers.md): lane runs, piece after piece. A lane run is a stretch of one
/// lane, its columns first_col..last_col, holding cells to cover with no gap of two
/// columns or more. Runs of neighbouring lanes whose columns touch form a piece. A piece
/// is swept run after run from the end lane with the end nearest the robot (where that
/// lane's sweep begins), so that every lane is swept in one pass and the robot never
/// crosses swept ground back to a lane it skipped; then the next piece, the nearest to
/// where the last ended. A convex region is one
/// piece of one run per lane; a region that grew by a dead robot's cells across swept
/// ground is two. A pure function, in the manner of assign_help.
#include <cstdint>
#include <utility>
#include <vector>

#include "agent/core/controller.hpp"
#include "common/grid.hpp"

namespace swarm {

/// How the grid's rows fall into lanes (Lanes, agent/core/lanes.hpp).
struct LaneLayout {
  /// Per grid row, its lane.
  std::vector<int> lane_of_row;
  /// Per lane, its rows (inclusive).
  std::vector<std::pair<int, int>> rows;
};

/// The runs of the `open` cells (1: to cover) in sweep order from `from` (m).
/// @throws std::invalid_argument if `open` is not one entry per grid cell, or the layout
///         not one lane per grid row
std::vector<LaneRun> plan_lane_runs(const Grid& grid, const LaneLayout& layout, const std::vector<std::uint8_t>& open,
                                    const Vec2& from);

}  // namespace swarm
