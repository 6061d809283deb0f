// The balanced partition of issue #23 (agent/core/balanced_partition.hpp)
// against answers worked by hand.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "agent/core/balanced_partition.hpp"

namespace swarm {
namespace {

/// Centres of a cols x rows grid of 1 m cells from the origin.
std::vector<Vec2> grid_centres(int cols, int rows) {
  std::vector<Vec2> out;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) out.emplace_back(c + 0.5, r + 0.5);
  }
  return out;
}

int cells_of(const BalancedPartition& p, int robot) {
  return static_cast<int>(std::count(p.owner.begin(), p.owner.end(), robot));
}

TEST(BalancedPartition, TwoRobotsPlacedAlikeSplitTheFieldInHalves) {
  const BalancedPartition p = balance_partition(grid_centres(10, 10), {Vec2(2.5, 5.0), Vec2(7.5, 5.0)}, {});
  EXPECT_EQ(cells_of(p, 0), 50);
  EXPECT_EQ(cells_of(p, 1), 50);
  EXPECT_DOUBLE_EQ(p.finish_steps[0],
                   p.finish_steps[1]);  // 0.5 m trip + 50 cells
  EXPECT_DOUBLE_EQ(p.finish_steps[0], 50.5);
}

TEST(BalancedPartition, TheTripToTheRegionCounts) {
  // A strip of 100 x 2 cells, robots at x = 0 and x = 10, 1 m and 2 cells per
  // step. With robot 0 taking x < k: T0 = 0.5 + 2k / 2 = 0.5 + k; robot 1 goes
  // 0.5 + (k - 10) to its first cell and covers 2 (100 - k) cells: T1 = k - 9.5
  // + 100 - k = 90.5. So k = 90: robot 1 leaves its own start's surroundings to
  // robot 0 and sweeps the far end.
  BalanceCosts costs;
  costs.cells_per_step = 2.0;
  costs.tolerance = 0.005;
  const BalancedPartition p = balance_partition(grid_centres(100, 2), {Vec2(0.0, 1.0), Vec2(10.0, 1.0)}, costs);
  EXPECT_NEAR(cells_of(p, 0), 180, 2);
  EXPECT_NEAR(cells_of(p, 1), 20, 2);
  EXPECT_NEAR(p.finish_steps[0], 90.5, 1.0);
  EXPECT_NEAR(p.finish_steps[1], 90.5, 1.0);
  EXPECT_LT(p.weight[1], p.weight[0]);
}

TEST(BalancedPartition, RandomStartsFinishTogetherWhereVoronoiCellsDoNot) {
  const std::vector<Vec2> cells = grid_centres(40, 40);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> at(0.0, 40.0);
  std::vector<std::optional<Vec2>> starts;
  for (int i = 0; i < 10; ++i) starts.emplace_back(Vec2(at(rng), at(rng)));
  BalanceCosts costs;
  costs.cells_per_step = 4.0 / 3.0;
  costs.tolerance = 0.01;
  BalanceCosts voronoi = costs;
  voronoi.max_iterations = 0;  // the weights stay 0: the plain Voronoi cells
  const auto spread = [](const BalancedPartition& p) {
    const auto [lo, hi] = std::minmax_element(p.finish_steps.begin(), p.finish_steps.end());
    return (*hi - *lo) / *hi;
  };
  const BalancedPartition plain = balance_partition(cells, starts, voronoi);
  const BalancedPartition balanced = balance_partition(cells, starts, costs);
  // From 42 to 240 steps with the Voronoi cells to within the tolerance (0.94 % apart
  // after 41 iterations; one step for all robots stalled 2.7 % apart).
  EXPECT_GT(spread(plain), 0.3);
  EXPECT_LE(spread(balanced), costs.tolerance) << "after " << balanced.iterations << " iterations";
  // The same inputs give the same partition (every agent computes it alike).
  EXPECT_EQ(balance_partition(cells, starts, costs).owner, balanced.owner);
  int total = 0;
  for (int i = 0; i < 10; ++i) total += cells_of(balanced, i);
  EXPECT_EQ(total, 1600);  // every cell has an owner
}

TEST(BalancedPartition, ARobotThatTakesNoPartGetsNothingAndBadCostsAreRefused) {
  const BalancedPartition p =
      balance_partition(grid_centres(10, 10), {Vec2(2.5, 5.0), std::nullopt, Vec2(7.5, 5.0)}, {});
  EXPECT_EQ(cells_of(p, 1), 0);
  EXPECT_EQ(p.finish_steps[1], 0.0);
  EXPECT_EQ(cells_of(p, 0) + cells_of(p, 2), 100);
  BalanceCosts bad;
  bad.speed = 0.0;
  EXPECT_THROW(balance_partition(grid_centres(2, 2), {Vec2(0, 0)}, bad), std::invalid_argument);
  EXPECT_EQ(finish_steps({}, Vec2(0, 0), {}), 0.0);
}

TEST(BalancedPartition, EveryCellGoesToTheRobotOfLeastPower) {
  // The owners are computed row by row from the lower envelope of the robots'
  // lines; here each is checked against the power of every robot, cell by cell,
  // under the weights the balance returns, with cells left out (covered ones)
  // and starts in one column.
  std::vector<Vec2> cells;
  for (const Vec2& c : grid_centres(60, 45)) {
    if (static_cast<int>(c.x() * 7 + c.y() * 3) % 5 != 0) cells.push_back(c);
  }
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> at(0.0, 45.0);
  std::vector<std::optional<Vec2>> starts;
  for (int i = 0; i < 14; ++i) starts.emplace_back(Vec2(at(rng) * 60.0 / 45.0, at(rng)));
  starts.emplace_back(Vec2(starts[3]->x(), 40.0));  // the same slope as robot 3 on every row
  starts[5].reset();
  // Also with the squared y distance weighed 0.8.
  for (const double k : {1.0, 0.8}) {
    BalanceCosts costs;
    costs.y_distance_weight = k;
    const BalancedPartition p = balance_partition(cells, starts, costs);
    ASSERT_GT(p.iterations, 0);
    const auto power = [&](std::size_t c, std::size_t i) {
      const Vec2 d = cells[c] - *starts[i];
      return d.x() * d.x() + k * d.y() * d.y() - p.weight[i];
    };
    for (std::size_t c = 0; c < cells.size(); ++c) {
      double least = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < starts.size(); ++i) {
        if (starts[i]) least = std::min(least, power(c, i));
      }
      ASSERT_GE(p.owner[c], 0);
      ASSERT_NE(p.owner[c], 5);
      EXPECT_LE(power(c, static_cast<std::size_t>(p.owner[c])), least + 1e-9 * (1.0 + std::abs(least)))
          << "k " << k << " cell " << c;
    }
  }
  BalanceCosts bad;
  bad.y_distance_weight = 0.0;
  EXPECT_THROW(balance_partition(cells, starts, bad), std::invalid_argument);
}

TEST(BalancedPartition, WithBandsTheTripGoesToTheNearerEndBand) {
  // 10 x 10 cells of 1 m in bands of two rows. From (5.5, 6.2) the nearest cell is 0.3 m
  // away; the sweep of a band begins at one of its ends, x = 0.5 or 9.5: those of the top
  // band (y = 8.5 and 9.5) are hypot(4, 2.3) m away at the nearest, of the bottom band
  // (y = 0.5 and 1.5) hypot(4, 4.7). A region swept band after band from its nearer end
  // finishes hypot(4, 2.3) + 100 steps on.
  BalanceProblem problem;
  problem.cells = grid_centres(10, 10);
  for (const Vec2& c : problem.cells) problem.bands.push_back(static_cast<int>(c.y()) / 2);
  problem.starts = {Vec2(5.5, 6.2)};
  EXPECT_NEAR(balance_partition(problem, {}).finish_steps[0], std::hypot(4.0, 2.3) + 100.0, 1e-9);
  problem.bands.clear();
  EXPECT_NEAR(balance_partition(problem, {}).finish_steps[0], 100.3, 1e-9);
  // Work held already adds to the time.
  problem.base_steps = {40.0};
  EXPECT_NEAR(balance_partition(problem, {}).finish_steps[0], 140.3, 1e-9);
  // Bad input is named.
  problem.base_steps = {1.0, 2.0};
  EXPECT_THROW(balance_partition(problem, {}), std::invalid_argument);
  problem.base_steps.clear();
  problem.bands.assign(problem.cells.size(), 0);
  problem.bands[0] = 1;  // the first row's bands differ
  EXPECT_THROW(balance_partition(problem, {}), std::invalid_argument);
  problem.bands.assign(3, 0);
  EXPECT_THROW(balance_partition(problem, {}), std::invalid_argument);
  for (std::size_t c = 0; c < problem.cells.size(); ++c) problem.bands.push_back(9 - static_cast<int>(c / 10));
  problem.bands.erase(problem.bands.begin(), problem.bands.begin() + 3);  // falling with y
  EXPECT_THROW(balance_partition(problem, {}), std::invalid_argument);
}

TEST(BalancedPartition, ByLanesTheSweepIsTimedBandAfterBand) {
  // Three one-row bands of 1 m cells, from x = 0.5 to 3.5, 5.5 and 7.5: extents of 3,
  // 5 and 7 m. The left ends line up, the right ones step 2 m out a band, so each change
  // of band goes 1 m on the left and sqrt(5) m on the right, sqrt(5) / 2 + 1 / 2 on
  // average. From (0.5, 0.5), on the first band, at 1 m a step and 1.3 steps a band:
  // 15 + 2 (1 + sqrt(5)) / 2 + 3 x 1.3 steps. By cells: 18 cells at 1 a step.
  BalanceProblem problem;
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col <= 3 + 2 * row; ++col) {
      problem.cells.emplace_back(col + 0.5, row + 0.5);
      problem.bands.push_back(row);
    }
  }
  problem.starts = {Vec2(0.5, 0.5)};
  BalanceCosts costs;
  EXPECT_NEAR(balance_partition(problem, costs).finish_steps[0], 18.0, 1e-9);
  costs.sweep_time = SweepTime::kLanes;
  costs.steps_per_band = 1.3;
  EXPECT_NEAR(balance_partition(problem, costs).finish_steps[0], 15.0 + 1.0 + std::sqrt(5.0) + 3.9, 1e-9);
  // Two rows in one band are one lane: the extent of both, the mean of their y.
  BalanceProblem two = problem;
  two.bands = std::vector<int>(problem.cells.size(), 0);
  for (std::size_t c = 0; c < two.cells.size(); ++c) two.bands[c] = two.cells[c].y() < 1.0 ? 0 : 1;
  // Band 0: 3 m; band 1 (rows 1 and 2, y = 1.5 and 2.5, mean 29 / 14 over 14 cells): 7 m.
  const double dy = (6 * 1.5 + 8 * 2.5) / 14.0 - 0.5;
  EXPECT_NEAR(balance_partition(two, costs).finish_steps[0],
              10.0 + 0.5 * (dy + std::hypot(4.0, dy)) + 2.6, 1e-9);
  // Lanes need bands.
  problem.bands.clear();
  EXPECT_THROW(balance_partition(problem, costs), std::invalid_argument);
}

TEST(BalancedPartition, ByLanesRandomStartsFinishTogether) {
  // 80 x 80 cells of 1 m in bands of 1, 2, 1 rows (the lanes' pattern), 16 starts at
  // random: each robot's step of its own brings the estimates within the tolerance (one
  // step for all robots left E1's 30 robots of seed 3 8 % apart by lanes).
  BalanceProblem problem;
  problem.cells = grid_centres(80, 80);
  for (const Vec2& c : problem.cells) problem.bands.push_back(static_cast<int>(std::floor(c.y() * 0.75)));
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> at(0.0, 80.0);
  for (int i = 0; i < 16; ++i) problem.starts.emplace_back(Vec2(at(rng), at(rng)));
  BalanceCosts costs;
  costs.sweep_time = SweepTime::kLanes;
  const BalancedPartition p = balance_partition(problem, costs);
  const auto [lo, hi] = std::minmax_element(p.finish_steps.begin(), p.finish_steps.end());
  EXPECT_LE((*hi - *lo) / *hi, costs.tolerance) << "after " << p.iterations << " iterations";
  EXPECT_GT(*lo, 0.0);
}

}  // namespace
}  // namespace swarm
