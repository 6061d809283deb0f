// The sweep order of a region (agent/core/sweep_plan.hpp) against layouts worked by hand.
#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>

#include "agent/core/lanes.hpp"
#include "agent/core/sweep_plan.hpp"

namespace swarm {
namespace {

/// 1 m cells, lanes of two rows each.
LaneLayout two_row_lanes(int rows) {
  LaneLayout layout;
  for (int row = 0; row < rows; ++row) layout.lane_of_row.push_back(row / 2);
  for (int lane = 0; 2 * lane < rows; ++lane) layout.rows.emplace_back(2 * lane, std::min(2 * lane + 1, rows - 1));
  return layout;
}

std::vector<std::uint8_t> fill(const Grid& grid, int col0, int col1, int row0, int row1,
                               std::vector<std::uint8_t> open = {}) {
  if (open.empty()) open.assign(grid.cell_count(), 0);
  for (int row = row0; row <= row1; ++row) {
    for (int col = col0; col <= col1; ++col) open[grid.index(col, row)] = 1;
  }
  return open;
}

TEST(SweepPlan, TheWayToAStretchsNearerEndCountsTheRowsSpanFromThePoint) {
  // A stretch from x = 2 to 10, its rows' centres from y = 4 to 5.
  // Level with it: only x counts, to the nearer end.
  EXPECT_DOUBLE_EQ(distance_to_nearer_end(2.0, 10.0, 4.0, 5.0, Vec2(3.0, 4.5)), 1.0);
  EXPECT_DOUBLE_EQ(distance_to_nearer_end(2.0, 10.0, 4.0, 5.0, Vec2(12.0, 5.0)), 2.0);
  // Below: a 3-4-5 triangle to the left end (x 2, y 4) from (5, 0); the right end is farther.
  EXPECT_DOUBLE_EQ(distance_to_nearer_end(2.0, 10.0, 4.0, 5.0, Vec2(5.0, 0.0)), 5.0);
  // Above: to the row span's top (y 5), then to the right end.
  EXPECT_DOUBLE_EQ(distance_to_nearer_end(2.0, 10.0, 4.0, 5.0, Vec2(10.0, 9.0)), 4.0);
}

TEST(SweepPlan, AConvexRegionIsOneRunPerLaneFromTheNearerEnd) {
  const Grid grid(FieldSpec{20.0, 12.0}, 1.0);
  const auto open = fill(grid, 3, 9, 0, 11);
  const auto up = plan_lane_runs(grid, two_row_lanes(12), open, Vec2(5.0, 1.0));
  ASSERT_EQ(up.size(), 6u);
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(up[k].lane, k);
    EXPECT_EQ(up[k].first_col, 3);
    EXPECT_EQ(up[k].last_col, 9);
  }
  const auto down = plan_lane_runs(grid, two_row_lanes(12), open, Vec2(5.0, 10.0));
  EXPECT_EQ(down.front().lane, 5);
  EXPECT_EQ(down.back().lane, 0);
}

TEST(SweepPlan, TheSweepBeginsAtTheEndLaneWhoseEndIsNearer) {
  // A region narrowing upward: lane k holds columns 2k .. 19 - 2k, lane 5 columns 9-10.
  // From (10, 4.5) the bottom lane's cells are 3 m away, its ends hypot(9.5, 3) = 9.96 m;
  // the top lane's cells 6 m, its ends hypot(0.5, 6) = 6.02 m: the sweep begins on top.
  const Grid grid(FieldSpec{20.0, 12.0}, 1.0);
  std::vector<std::uint8_t> open;
  for (int lane = 0; lane < 6; ++lane) {
    open = fill(grid, std::min(2 * lane, 9), std::max(19 - 2 * lane, 10), 2 * lane, 2 * lane + 1, open);
  }
  const auto order = plan_lane_runs(grid, two_row_lanes(12), open, Vec2(10.0, 4.5));
  ASSERT_EQ(order.size(), 6u);
  EXPECT_EQ(order.front().lane, 5);
  EXPECT_EQ(order.back().lane, 0);
}

TEST(SweepPlan, TwoPiecesAreSweptOneAfterTheOther) {
  // A piece in columns 0-4 and one in columns 12-19, both over lanes 0-3: the robot at the
  // bottom of the west piece sweeps it upward, then the east piece downward from its top,
  // the end nearer where the west piece ended. A gap of one column joins runs.
  const Grid grid(FieldSpec{20.0, 8.0}, 1.0);
  auto open = fill(grid, 0, 4, 0, 7);
  open = fill(grid, 12, 19, 0, 7, open);
  open = fill(grid, 6, 6, 0, 1, open);  // one column apart from the west piece, on lane 0
  const auto order = plan_lane_runs(grid, two_row_lanes(8), open, Vec2(1.0, 0.5));
  ASSERT_EQ(order.size(), 8u);
  EXPECT_EQ(order[0].lane, 0);
  EXPECT_EQ(order[0].first_col, 0);
  EXPECT_EQ(order[0].last_col, 6);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(order[k].lane, k);
    EXPECT_LT(order[k].last_col, 10);
    EXPECT_EQ(order[4 + k].lane, 3 - k);
    EXPECT_EQ(order[4 + k].first_col, 12);
    EXPECT_EQ(order[4 + k].last_col, 19);
  }
  EXPECT_TRUE(
      plan_lane_runs(grid, two_row_lanes(8), std::vector<std::uint8_t>(grid.cell_count(), 0), Vec2(0, 0)).empty());
  EXPECT_THROW(plan_lane_runs(grid, two_row_lanes(8), {1, 0}, Vec2(0, 0)), std::invalid_argument);
  EXPECT_THROW(plan_lane_runs(grid, two_row_lanes(6), open, Vec2(0, 0)), std::invalid_argument);
}

}  // namespace
}  // namespace swarm
