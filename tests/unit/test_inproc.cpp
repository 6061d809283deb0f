// Whole missions in one process (the same cores as the multi-process run).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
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
  // The replicas agree at every exchange (every step's deltas reach everyone).
  EXPECT_GE(s.replica_checks, s.steps / 10);
  EXPECT_EQ(s.replica_splits, 0);
}

TEST(InprocFailures, ARobotDyingDuringSearchIsTakenOverBothWays) {
  // Robot 1 dies at step 5 with most of its Voronoi cell left: the paper's way (its
  // cells keep their concentration) and handed over to the live robot with the nearest
  // start, the field is covered and its cells get covered after the failure.
  for (const bool hand_over : {false, true}) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      MissionConfig m = small(4, seed);
      m.controller.bc.repartition_on_failure = hand_over;
      m.failures = {FailureSpec{1, 5, FailureSpec::Kind::kKill, 0}};
      const RunSummary s = run_inproc(m);
      EXPECT_TRUE(s.full_coverage) << "seed " << seed << " hand over " << hand_over;
      EXPECT_EQ(s.live_robots, 3);
      ASSERT_EQ(s.failures.size(), 1u);
      EXPECT_GT(s.failures[0].cells_left, 0);
      ASSERT_TRUE(s.failures[0].takeover_steps);
      EXPECT_GT(*s.failures[0].takeover_steps, 0);
      EXPECT_LE(*s.failures[0].takeover_steps + 5, *s.steps_to_full_coverage);
    }
  }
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

/// Robot 0 of a 2-robot mission, from (5, 5), for `steps` steps: its pose follows its
/// commands unless `frozen` (its motors failed). Robot 1 stays `peer_offset` (m) from it
/// and reports that position in a delta at every exchange; robot 0's frames list it
/// among the neighbours when `sees`. @returns the core after the last step.
std::unique_ptr<AgentCore> drive_robot_0(int steps, bool frozen, const Vec2& peer_offset, bool sees) {
  MissionConfig m = default_scenario();
  m.robots.count = 2;
  auto core = std::make_unique<AgentCore>(m, 0);
  Pose2 pose{Vec2(5.0, 5.0), 0.0};
  for (int k = 0; k < steps; ++k) {
    const Pose2 peer{pose.position + peer_offset, 0.0};
    SensingFrame f;
    f.robot = 0;
    f.step = static_cast<Step>(k);
    f.odometry = pose;
    if (sees) f.neighbours.push_back(RangeBearing{1, peer_offset.norm(), std::atan2(peer_offset.y(), peer_offset.x())});
    core->observe(f);
    core->set_live({0, 1});
    if (k == 0)
      core->partition({PeerState{0, 0, pose, AgentMode::kSearching}, PeerState{1, 0, peer, AgentMode::kSearching}});
    if (core->exchange_due(f.step)) {
      core->take_delta();
      CoverageDelta d;
      d.robot = 1;
      d.step = f.step;
      d.position = peer.position;
      core->merge(d);
    }
    const ControllerOutput out = core->decide();
    if (!frozen) pose.position += out.command.velocity;
  }
  return core;
}

TEST(AgentCoreFailures, ARobotThatIsCommandedButNeverMovesTakesItsMotorsForFailed) {
  const Vec2 far(25.0, 25.0);
  EXPECT_NE(drive_robot_0(40, false, far, false)->mode(), AgentMode::kFailed);
  const auto stuck = drive_robot_0(40, true, far, false);
  EXPECT_EQ(stuck->mode(), AgentMode::kFailed);
  EXPECT_EQ(stuck->decide().command.velocity, Vec2(0.0, 0.0));  // it holds still
  EXPECT_TRUE(stuck->take_delta().disabled);                    // and tells the others
}

TEST(AgentCoreFailures, ARobotThatNeverSeesAPeerBesideItTakesItsSensorForBlind) {
  const Vec2 beside(1.0, 0.0);
  EXPECT_NE(drive_robot_0(25, false, beside, true)->mode(), AgentMode::kFailed);
  EXPECT_NE(drive_robot_0(5, false, beside, false)->mode(), AgentMode::kFailed);  // one exchange is not enough
  EXPECT_EQ(drive_robot_0(25, false, beside, false)->mode(), AgentMode::kFailed);
}

TEST(InprocFailures, FailedMotorsAndABlindSensorAreSimulatedAndTheFieldStillGetsCovered) {
  for (const auto kind : {FailureSpec::Kind::kMotors, FailureSpec::Kind::kBlind}) {
    MissionConfig m = small(4, 2);
    m.failures = {FailureSpec{1, 5, kind, 0}};
    const RunSummary s = run_inproc(m);
    EXPECT_TRUE(s.full_coverage) << failure_kind_name(kind);
    EXPECT_EQ(s.live_robots, 4);  // the process lives on
    ASSERT_EQ(s.failures.size(), 1u);
    EXPECT_EQ(s.failures[0].kind, failure_kind_name(kind));
  }
}

TEST(AgentCoreTargets, ASightingIsReportedOnceWithItsPositionAndMergedDeterministically) {
  MissionConfig m = default_scenario();
  m.robots.count = 2;
  AgentCore core(m, 1);
  SensingFrame f;
  f.robot = 1;
  f.step = 0;
  f.odometry.position = Vec2(10.0, 10.0);
  f.odometry.heading = std::numbers::pi / 2;                         // facing +y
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

namespace swarm {
namespace {

/// 8 robots on a 20 m field, two static targets trapped by 4 each for 300 steps.
MissionConfig two_targets(const std::string& controller) {
  MissionConfig m = default_scenario();
  m.field = FieldSpec{20.0, 20.0};
  m.robots.count = 8;
  m.controller.name = controller;
  m.targets = {TargetSpec{1, Vec2(5.0, 14.0), 0.1, {}}, TargetSpec{2, Vec2(14.0, 6.0), 0.1, {}}};
  m.trapping.enabled = true;
  m.trapping.ring_radius = 0.7;
  m.trapping.hold_steps = 300;
  m.termination.stop_on_full_coverage = false;
  m.termination.max_steps = 4000;
  return m;
}

TEST(InprocTrapping, TwoStaticTargetsGetFourEvenlySpacedRobotsEach) {
  MissionConfig m = two_targets("bc");
  for (std::uint64_t seed : {1u, 5u}) {
    m.seed = seed;
    const RunSummary s = run_inproc(m);
    EXPECT_TRUE(s.full_coverage) << "seed " << seed;  // trapping starts once the field is covered
    ASSERT_TRUE(s.time_to_trap) << "seed " << seed;
    EXPECT_GT(*s.time_to_trap, *s.steps_to_full_coverage);
    EXPECT_EQ(s.steps, *s.time_to_trap + 299);  // ended after the ring held 300 steps
    ASSERT_EQ(s.traps.size(), 2u);
    for (const auto& t : s.traps) {
      EXPECT_EQ(t.robots, 4);
      EXPECT_EQ(t.on_ring, 4) << "target " << t.target_id;
      EXPECT_NEAR(t.ring_radius_ratio, 1.0, 0.1);
      EXPECT_GT(t.angular_uniformity, 0.9) << "seed " << seed << " target " << t.target_id;
    }
  }
}

TEST(InprocPartition, TheBalancedPartitionCoversTheFieldTheSameEveryTime) {
  MissionConfig m = small(5, 3);
  m.controller.partition = SearchPartition::kBalanced;
  const RunSummary a = run_inproc(m);
  EXPECT_TRUE(a.full_coverage);
  EXPECT_EQ(a.robot_collisions, 0);
  const RunSummary b = run_inproc(m);
  EXPECT_EQ(b.steps, a.steps);
  EXPECT_EQ(b.covered_cells, a.covered_cells);
  // The wall-clock mode has it too (tests/process/wall_tests.py: wall_balanced_partition).
  EXPECT_EQ(default_scenario({"controller { partition: BALANCED } clock { mode: WALL }"}).controller.partition,
            SearchPartition::kBalanced);
}

TEST(InprocTrapping, TheNearestAssignmentIsTheControllersChoice) {
  // One target in the middle, one in a corner: the corner one is the nearer for 9 % of
  // the field only, so with no quota most robots go to the middle one.
  MissionConfig m = two_targets("bc");
  m.targets = {TargetSpec{1, Vec2(10.0, 10.0), 0.1, {}}, TargetSpec{2, Vec2(18.5, 18.5), 0.1, {}}};
  m.controller.assignment = TargetAssignment::kNearest;
  const RunSummary nearest = run_inproc(m);
  m.controller.assignment = TargetAssignment::kShares;
  const RunSummary balanced = run_inproc(m);
  // The world judges a trap by Algorithm 2's shares (4 a target, TargetTrap::robots):
  // with no quota the corner target never gets its share and the mission is never
  // trapped, while the middle one gathers the rest.
  ASSERT_TRUE(balanced.time_to_trap);
  EXPECT_FALSE(nearest.time_to_trap);
  ASSERT_EQ(nearest.traps.size(), 2u);
  ASSERT_EQ(balanced.traps.size(), 2u);
  for (const auto& t : balanced.traps) EXPECT_EQ(t.on_ring, 4) << "target " << t.target_id;
  EXPECT_GT(nearest.traps[0].on_ring, 4);
  EXPECT_LT(nearest.traps[1].on_ring, 4);
  EXPECT_EQ(nearest.traps[0].on_ring + nearest.traps[1].on_ring, 8);
  // NEAREST keeps nobody back for targets still to find: refused with expected_targets.
  try {
    default_scenario({"controller { assignment: NEAREST } trapping { enabled: true expected_targets: 2 }"});
    ADD_FAILURE() << "NEAREST with expected_targets was accepted";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("controller.assignment"), std::string::npos) << e.what();
  }
}

TEST(InprocTrapping, ApfTrapsWithItsOwnPotentialNotBcs) {
  // The same two targets as above, trapped by APF: attraction to the ring's nearest point
  // and Khatib's repulsion between ring-mates, none of BC's Eqs. 8-11.
  MissionConfig m = two_targets("apf");
  for (std::uint64_t seed : {1u, 5u}) {
    m.seed = seed;
    const RunSummary s = run_inproc(m);
    EXPECT_EQ(s.controller, "apf");
    EXPECT_TRUE(s.full_coverage) << "seed " << seed;
    ASSERT_TRUE(s.time_to_trap) << "seed " << seed;
    EXPECT_EQ(s.robot_collisions, 0);
    ASSERT_EQ(s.traps.size(), 2u);
    for (const auto& t : s.traps) {
      EXPECT_EQ(t.on_ring, 4) << "seed " << seed << " target " << t.target_id;
      EXPECT_NEAR(t.ring_radius_ratio, 1.0, 0.1);
      // Less even than BC's (above 0.9): the ring-mates' repulsion ends at R = 0.8 m, short
      // of the even spacing of 1.1 m (measured 0.59-0.71).
      EXPECT_GT(t.angular_uniformity, 0.5) << "seed " << seed << " target " << t.target_id;
    }
  }
}

}  // namespace
}  // namespace swarm
