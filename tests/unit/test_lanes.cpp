// Sweep lanes (agent/core/lanes.hpp): geometry, on-lane counting, and closed-loop runs
// that sense more than one cell per step with the whole area sensed.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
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

TEST(Lanes, RowsFallIntoLanesWithNoCentreInReachOfTwoLines) {
  // Field heights around every phase of the top row against the 1, 2, 1 pattern.
  for (double height : {17.0, 20.0, 300.0, 10.3 * kL, 10.6 * kL, 11.1 * kL, 11.45 * kL, 12.2 * kL, 13.49 * kL}) {
    const Grid grid(FieldSpec{10.0, height}, kL);
    const Lanes lanes(grid, true, kR);
    ASSERT_TRUE(lanes.enabled());
    EXPECT_NEAR(lanes.height(), 4.0 * kL / 3.0, 1e-12);
    int next_row = 0;
    for (int lane = 0; lane < lanes.count(); ++lane) {
      const auto [first, last] = lanes.rows(lane);
      EXPECT_EQ(first, next_row) << "H " << height << " lane " << lane;  // no row twice or skipped
      EXPECT_LE(last - first, 1);
      for (int row = first; row <= last; ++row) {
        const CellIndex c = grid.index(3, row);
        EXPECT_EQ(lanes.lane_of(c), lane);
        EXPECT_DOUBLE_EQ(lanes.aim(c).x(), grid.centre(c).x());
        // Its own line sees the centre with room to spare, every other line misses it.
        EXPECT_LE(std::abs(lanes.line(lane) - grid.centre(c).y()), 0.75 * kR) << "H " << height << " row " << row;
        for (int other = 0; other < lanes.count(); ++other) {
          if (other != lane) {
            EXPECT_GE(std::abs(lanes.line(other) - grid.centre(c).y()), 1.15 * kR);
          }
        }
      }
      EXPECT_LE(lanes.line(lane), height);  // on the field
      next_row = last + 1;
      // The strips meet: neighbouring lines at most h apart, each strip 2R high.
      if (lane > 0) {
        EXPECT_LE(lanes.line(lane) - lanes.line(lane - 1), lanes.height() + 1e-12);
      }
    }
    EXPECT_EQ(next_row, grid.rows());
    EXPECT_LE(lanes.line(0) - kR, 0.0);
    EXPECT_GE(lanes.line(lanes.count() - 1) + kR, height) << "H " << height;
  }
}

TEST(Lanes, DisabledMeansCellCentresAndOtherGridsAreRejected) {
  const Grid grid(FieldSpec{10.0, 10.0}, kL);
  const Lanes none(grid, false, kR);
  EXPECT_FALSE(none.enabled());
  EXPECT_EQ(none.aim(grid.index(3, 4)), grid.centre(grid.index(3, 4)));
  EXPECT_THROW(Lanes(grid, true, 1.2 * kR), std::invalid_argument);
}

TEST(Lanes, SweepEndsShortOfTheNextColumnButItsStripMeetsTheNextSweep) {
  const Grid grid(FieldSpec{10.0, 10.0}, kL);
  const Lanes lanes(grid, true, kR);
  const double s = lanes.end_inset();
  EXPECT_GT(0.5 * kL + s, kR);  // the centre beyond the edge stays out of the disk
  // At s from the edge the disk still covers the band's height, h / 2 from the line, at
  // the edge itself: sweeps ending there from both sides leave no gap.
  EXPECT_GE(std::sqrt(kR * kR - s * s), 0.5 * lanes.height());
}

TEST(Lanes, SweepEndsShortOfTheFieldsEdgeAndItsStripsStillReachIt) {
  for (double height : {17.0, 20.0, 300.0, 10.3 * kL, 10.6 * kL, 11.1 * kL, 11.45 * kL, 12.2 * kL, 13.49 * kL}) {
    const Grid grid(FieldSpec{10.0, height}, kL);
    const Lanes lanes(grid, true, kR);
    for (int lane = 0; lane < lanes.count(); ++lane) {
      EXPECT_GE(lanes.edge_inset(lane), 0.0);
      EXPECT_LE(lanes.edge_inset(lane), lanes.end_inset());
    }
    // Every point of the field's side edges lies in the disk of some lane's last stop.
    for (double y = 0.0; y <= height; y += 0.01) {
      double nearest = std::numeric_limits<double>::infinity();
      for (int lane = 0; lane < lanes.count(); ++lane) {
        nearest = std::min(nearest, std::hypot(lanes.edge_inset(lane), y - lanes.line(lane)));
      }
      EXPECT_LE(nearest, kR + 1e-12) << "H " << height << " y " << y;
    }
    // Lanes with a neighbour h away on both sides stop end_inset short, as inside.
    EXPECT_DOUBLE_EQ(lanes.edge_inset(lanes.count() / 2), lanes.end_inset()) << "H " << height;
  }
}

TEST(LaneSweep, DrivingALaneVisitsItsRowsAndNoOthers) {
  const Grid grid(FieldSpec{20.0, 40.0}, kL);
  const Lanes lanes(grid, true, kR);
  for (int lane = 0; lane < lanes.count(); ++lane) {
    const double y = lanes.line(lane);
    LaneSweep sweep(grid, lanes, kR, kR);
    DiskSweep world(grid, kR);  // what the world counts on the same path
    std::vector<CellIndex> counted = sweep.place({0.0, y});
    std::vector<CellIndex> visited = world.place({0.0, y});
    // From column centre to column centre, as the controller steers (a centre near the
    // disk's rim may fall between the samples of a longer move, for the world as well).
    for (int col = 0; col < 16; ++col) {
      const Vec2 from(col == 0 ? 0.0 : (col - 0.5) * kL, y);
      const Vec2 to((col + 0.5) * kL, y);
      const auto& v = sweep.move(from, to);
      counted.insert(counted.end(), v.begin(), v.end());
      const auto& w = world.move(from, to);
      visited.insert(visited.end(), w.begin(), w.end());
    }
    for (CellIndex c : visited) EXPECT_EQ(lanes.lane_of(c), lane) << "lane " << lane << " reached another lane's cell";
    const auto [first, last] = lanes.rows(lane);
    for (int row = first; row <= last; ++row) {
      for (int col = 0; col < 16; ++col) {
        EXPECT_NE(std::find(counted.begin(), counted.end(), grid.index(col, row)), counted.end()) << col << "," << row;
      }
    }
  }
}

TEST(LaneSweep, WithoutLanesCountsWhatTheDiskSweepCounts) {
  const Grid grid(FieldSpec{15.0, 15.0}, kL);
  const Lanes none(grid, false, kR);
  LaneSweep lanes_sweep(grid, none, kR, kR);
  DiskSweep disk(grid, kR);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0.0, 15.0);
  Vec2 p(u(rng), u(rng));
  EXPECT_EQ(lanes_sweep.place(p), disk.place(p));
  for (int i = 0; i < 200; ++i) {
    const Vec2 q(std::clamp(p.x() + u(rng) / 10.0 - 0.75, 0.0, 15.0),
                 std::clamp(p.y() + u(rng) / 10.0 - 0.75, 0.0, 15.0));
    EXPECT_EQ(lanes_sweep.move(p, q), disk.move(p, q));
    p = q;
  }
}

MissionConfig lane_mission(int robots, bool sweep_lanes) {
  MissionConfig m = default_scenario();
  m.field = FieldSpec{20.0, 20.0};
  m.robots.count = robots;
  m.seed = 3;
  m.termination.max_steps = 5000;
  m.controller.bc.sweep_lanes = sweep_lanes;
  return m;
}

TEST(LanesClosedLoop, OneRobotSensesMoreThanOneCellPerStepAndTheWholeArea) {
  const RunSummary cells = run_inproc(lane_mission(1, false));
  const RunSummary lanes = run_inproc(lane_mission(1, true));
  ASSERT_TRUE(cells.full_coverage);
  ASSERT_TRUE(lanes.full_coverage);
  // Centre to centre: one cell per step at best (plus the few cells of the start disk).
  EXPECT_LE(*cells.efficiency, 1.02);
  EXPECT_GT(*lanes.efficiency, 1.05);      // 4/3 rows per lane: more than one cell per step
  EXPECT_GE(lanes.area_sensed_pct, 99.9);  // and no area left out to get there
}

TEST(LanesClosedLoop, FourRobotsOnLanesCoverEveryCentre) {
  // Robots sweeping one lane from both ends meet head-on and must get past each other
  // (a robot held back by the clearance counts as stuck and turns).
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    MissionConfig m = lane_mission(4, true);
    m.seed = seed;
    const RunSummary s = run_inproc(m);
    EXPECT_TRUE(s.full_coverage) << "seed " << seed;
  }
}

}  // namespace
}  // namespace swarm
