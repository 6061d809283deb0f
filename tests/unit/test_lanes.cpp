// Sweep lanes (agent/core/lanes.hpp): geometry, on-lane counting, and closed-loop runs
// that sense more than one cell per step with the whole area sensed.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "agent/core/lanes.hpp"
#include "common/disk_sweep.hpp"
#include "common/grid.hpp"
#include "deploy/inproc_driver.hpp"
#include "idl/proto/scenario_loader.hpp"

namespace swarm {
namespace {

constexpr double kR = 0.8;
const double kL = kR * std::numbers::sqrt2;

TEST(Lanes, TileTheFieldAndEveryAimIsWithinRangeOfItsCentre) {
  const Grid grid(FieldSpec{20.0, 17.0}, kL);
  const Lanes lanes(grid, 1.9, kR);
  ASSERT_TRUE(lanes.enabled());
  EXPECT_EQ(lanes.count(), static_cast<int>(std::ceil(17.0 / (1.9 * kR))));
  EXPECT_LE(lanes.height(), 1.9 * kR + 1e-12);
  EXPECT_NEAR(lanes.height() * lanes.count(), 17.0, 1e-9);
  int next_row = 0;
  for (int lane = 0; lane < lanes.count(); ++lane) {
    const auto [first, last] = lanes.rows(lane);
    EXPECT_EQ(first, next_row) << "lane " << lane;  // consecutive, no row twice or skipped
    for (int row = first; row <= last; ++row) {
      for (int col = 0; col < grid.cols(); ++col) {
        const CellIndex c = grid.index(col, row);
        EXPECT_EQ(lanes.lane_of(c), lane);
        EXPECT_LT((lanes.aim(c) - grid.centre(c)).norm(), kR);
        EXPECT_DOUBLE_EQ(lanes.aim(c).x(), grid.centre(c).x());
      }
    }
    next_row = std::max(next_row, last + 1);
  }
  EXPECT_EQ(next_row, grid.rows());
}

TEST(Lanes, ZeroWidthMeansCellCentresAndTooWideIsRejected) {
  const Grid grid(FieldSpec{10.0, 10.0}, kL);
  const Lanes none(grid, 0.0, kR);
  EXPECT_FALSE(none.enabled());
  EXPECT_EQ(none.aim(grid.index(3, 4)), grid.centre(grid.index(3, 4)));
  EXPECT_THROW(Lanes(grid, 2.1, kR), std::invalid_argument);
  EXPECT_THROW(Lanes(grid, -0.5, kR), std::invalid_argument);
}

TEST(LaneSweep, CountsOnlyTheCellsOfTheLaneItDrives) {
  const Grid grid(FieldSpec{20.0, 300.0}, kL);
  const Lanes lanes(grid, 1.9, kR);
  LaneSweep sweep(grid, lanes, kR);
  // A lane whose line reaches a centre of a neighbouring lane.
  int lane = -1;
  for (int k = 0; k < lanes.count() && lane < 0; ++k) {
    std::vector<CellIndex> in_range;
    cells_in_disk(grid, {8.5 * kL, lanes.line(k)}, kR, in_range);
    for (CellIndex c : in_range) {
      if (lanes.lane_of(c) != k) lane = k;
    }
  }
  ASSERT_GE(lane, 0);
  const double y = lanes.line(lane);
  std::vector<CellIndex> counted;
  // From column centre to column centre, as the controller steers (a centre near the
  // disk's rim may fall between the samples of a longer move, for the world as well).
  counted = sweep.place({0.5 * kL, y});
  for (int col = 0; col + 1 < 16; ++col) {
    const auto& v = sweep.move({(col + 0.5) * kL, y}, {(col + 1.5) * kL, y});
    counted.insert(counted.end(), v.begin(), v.end());
  }
  ASSERT_FALSE(counted.empty());
  // The neighbouring lane's centres that came within R are not counted; every cell of
  // the lane driven is, in every column driven.
  for (CellIndex c : counted) EXPECT_EQ(lanes.lane_of(c), lane);
  const auto [first, last] = lanes.rows(lane);
  for (int row = first; row <= last; ++row) {
    for (int col = 0; col < 16; ++col) {
      EXPECT_NE(std::find(counted.begin(), counted.end(), grid.index(col, row)), counted.end()) << col << "," << row;
    }
  }
}

TEST(LaneSweep, WithoutLanesCountsWhatTheDiskSweepCounts) {
  const Grid grid(FieldSpec{15.0, 15.0}, kL);
  const Lanes none(grid, 0.0, kR);
  LaneSweep lanes_sweep(grid, none, kR);
  DiskSweep disk(grid, kR);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0.0, 15.0);
  Vec2 p(u(rng), u(rng));
  EXPECT_EQ(lanes_sweep.place(p), disk.place(p));
  for (int i = 0; i < 200; ++i) {
    const Vec2 q(std::clamp(p.x() + u(rng) / 10.0 - 0.75, 0.0, 15.0), std::clamp(p.y() + u(rng) / 10.0 - 0.75, 0.0, 15.0));
    EXPECT_EQ(lanes_sweep.move(p, q), disk.move(p, q));
    p = q;
  }
}

MissionConfig lane_mission(int robots, double lane_width_r) {
  MissionConfig m = default_scenario();
  m.field = FieldSpec{20.0, 20.0};
  m.robots.count = robots;
  m.seed = 3;
  m.termination.max_steps = 5000;
  m.controller.bc.lane_width_r = lane_width_r;
  return m;
}

TEST(LanesClosedLoop, OneRobotSensesMoreThanOneCellPerStepAndTheWholeArea) {
  const RunSummary cells = run_inproc(lane_mission(1, 0.0));
  const RunSummary lanes = run_inproc(lane_mission(1, 1.9));
  ASSERT_TRUE(cells.full_coverage);
  ASSERT_TRUE(lanes.full_coverage);
  // Centre to centre: one cell per step at best (plus the few cells of the start disk).
  EXPECT_LE(*cells.efficiency, 1.02);
  EXPECT_GT(*lanes.efficiency, 1.05);  // strips of 1.9 R: more than one cell per step
  EXPECT_GE(lanes.area_sensed_pct, 99.9);     // and no area left out to get there
}

TEST(LanesClosedLoop, FourRobotsOnLanesCoverEveryCentre) {
  // Robots sweeping one lane from both ends meet head-on and must get past each other
  // (a robot held back by the clearance counts as stuck and turns).
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    MissionConfig m = lane_mission(4, 1.9);
    m.seed = seed;
    const RunSummary s = run_inproc(m);
    EXPECT_TRUE(s.full_coverage) << "seed " << seed;
  }
}

}  // namespace
}  // namespace swarm
