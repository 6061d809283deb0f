// Coverage as the world counts it (docs/spec.md): the sensing disk swept along a path,
// and the metrics over a hand-made path.
#include <gtest/gtest.h>

#include "common/disk_sweep.hpp"
#include "common/grid.hpp"
#include "world/core/coverage_metrics.hpp"

namespace swarm {
namespace {

TEST(DiskSweep, VisitsAreCellsNewlyInsideTheDisk) {
  const Grid grid(FieldSpec{10.0, 10.0}, 1.0);
  DiskSweep sweep(grid, 0.6);
  const auto start = sweep.place(Vec2(0.5, 0.5));
  EXPECT_EQ(start, (std::vector<CellIndex>{grid.index(0, 0)}));
  // Moving along row 0 to x = 3.5 enters the centres of columns 1, 2, 3 once each.
  const auto visits = sweep.move(Vec2(0.5, 0.5), Vec2(3.5, 0.5));
  EXPECT_EQ(visits, (std::vector<CellIndex>{grid.index(1, 0), grid.index(2, 0), grid.index(3, 0)}));
  // Staying put visits nothing.
  EXPECT_TRUE(sweep.move(Vec2(3.5, 0.5), Vec2(3.5, 0.5)).empty());
}

TEST(CoverageMetrics, HandMadePath) {
  // 3 x 1 grid of free cells; one robot goes 0 -> 1 -> 2 -> 1 -> 0.
  const Grid grid(FieldSpec{3.0, 1.0}, 1.0);
  CoverageMetrics m(grid);
  ASSERT_EQ(m.free_cells(), 3);
  m.add_visits({0});
  m.end_step(0);
  m.add_visits({1});
  m.end_step(1);
  EXPECT_FALSE(m.full());
  m.add_visits({2});
  m.end_step(2);
  EXPECT_TRUE(m.full());
  m.add_visits({1});
  m.end_step(3);
  m.add_visits({0});
  m.end_step(4);
  EXPECT_EQ(m.steps_to_full_coverage(), 2u);
  EXPECT_NEAR(m.recovered_rate_pct(), 100.0 * 2.0 / 3.0, 1e-12);  // cells 0 and 1 twice
  EXPECT_NEAR(m.redundancy(), (5.0 - 3.0) / 3.0, 1e-12);
  EXPECT_EQ(m.one_cell_per_step_ref(1), 3);
  EXPECT_EQ(m.one_cell_per_step_ref(2), 2);  // ceil(3 / 2)
}

}  // namespace
}  // namespace swarm
