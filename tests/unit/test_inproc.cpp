// Whole missions in one process (the same cores as the multi-process run).
#include <gtest/gtest.h>

#include "deploy/inproc_driver.hpp"
#include "idl/proto/scenario_loader.hpp"

namespace swarm {
namespace {

MissionConfig small(int robots, std::uint64_t seed) {
  MissionConfig m = default_scenario();
  m.field = FieldSpec{15.0, 12.0};
  m.robots.count = robots;
  m.seed = seed;
  m.termination.max_steps = 5000;
  return m;
}

TEST(Inproc, ReachesFullCoverageAndCountsFromGroundTruth) {
  const RunSummary s = run_inproc(small(4, 2));
  EXPECT_TRUE(s.full_coverage);
  ASSERT_TRUE(s.steps_to_full_coverage);
  EXPECT_EQ(s.covered_cells, s.free_cells);
  EXPECT_EQ(s.steps, *s.steps_to_full_coverage);
  ASSERT_TRUE(s.efficiency);
  EXPECT_LE(*s.efficiency, 1.0 + 1e-12);  // cannot beat one new cell per robot-step by much
  EXPECT_EQ(s.silent_robot_steps, 0);
}

TEST(Inproc, SameSeedSameRunOtherSeedOtherRun) {
  const auto a = run_inproc(small(5, 7));
  const auto b = run_inproc(small(5, 7));
  const auto c = run_inproc(small(5, 8));
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.recovered_rate_pct, b.recovered_rate_pct);
  EXPECT_EQ(a.collisions, b.collisions);
  EXPECT_TRUE(a.steps != c.steps || a.recovered_rate_pct != c.recovered_rate_pct);
}

TEST(Inproc, ExchangePeriodOneIsAlsoComplete) {
  MissionConfig m = small(3, 4);
  m.lockstep.exchange_period = 1;
  EXPECT_TRUE(run_inproc(m).full_coverage);
}

}  // namespace
}  // namespace swarm
