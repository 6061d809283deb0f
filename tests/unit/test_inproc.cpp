// Whole missions in one process (the same cores as the multi-process run).
#include <gtest/gtest.h>

#include <numbers>

#include "agent/core/agent_core.hpp"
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

namespace swarm {
namespace {

TEST(AgentCoreTargets, ASightingIsReportedOnceWithItsPositionAndMergedDeterministically) {
  MissionConfig m = default_scenario();
  m.robots.count = 2;
  AgentCore core(m, 1);
  SensingFrame f;
  f.robot = 1;
  f.step = 0;
  f.odometry.position = Vec2(10.0, 10.0);
  f.odometry.heading = std::numbers::pi / 2;      // facing +y
  f.targets.push_back(RangeBearing{4, 0.5, -std::numbers::pi / 2});  // to its right: +x
  core.observe(f);
  const auto reports = core.take_target_reports();
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_EQ(reports[0].target, 4);
  EXPECT_NEAR(reports[0].position.x(), 10.5, 1e-12);
  EXPECT_NEAR(reports[0].position.y(), 10.0, 1e-12);
  EXPECT_EQ(core.mode(), AgentMode::kLeading);
  f.step = 1;
  core.observe(f);
  EXPECT_TRUE(core.take_target_reports().empty());  // already known

  // Two agents merging the same reports in different orders keep the same sighting.
  AgentCore a(m, 0), b(m, 0);
  const TargetReport early{9, 1, 5, Vec2(1.0, 1.0)}, late{9, 0, 8, Vec2(1.1, 1.0)}, tie{9, 0, 5, Vec2(1.2, 1.0)};
  for (const auto& r : {early, late, tie}) a.merge_target(r);
  for (const auto& r : {late, tie, early}) b.merge_target(r);
  EXPECT_EQ(a.known_targets().at(9).reporter, 0);
  EXPECT_EQ(a.known_targets().at(9).step, 5u);
  EXPECT_EQ(b.known_targets().at(9).reporter, a.known_targets().at(9).reporter);
  EXPECT_EQ(b.known_targets().at(9).position, a.known_targets().at(9).position);
}

}  // namespace
}  // namespace swarm
