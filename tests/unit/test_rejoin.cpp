// A killed robot restarted with the same id takes the shared state from a peer's
// snapshot and carries on (issue #5, "snapshot on rejoin").
#include <gtest/gtest.h>

#include <cmath>

#include "agent/core/agent_core.hpp"
#include "deploy/inproc_driver.hpp"
#include "idl/proto/scenario_loader.hpp"
#include "idl/proto/snapshot_codec.hpp"

namespace swarm {
namespace {

MissionConfig restart_mission(bool hand_over, std::uint64_t seed) {
  MissionConfig m = default_scenario();
  m.field = FieldSpec{30.0, 24.0};  // about 200 steps for 4 robots
  m.robots.count = 4;
  m.seed = seed;
  m.termination.max_steps = 5000;
  m.controller.bc.repartition_on_failure = hand_over;
  m.failures = {FailureSpec{2, 15, FailureSpec::Kind::kKill, 0}};
  m.restarts = {RestartSpec{2, 45}};
  return m;
}

/// Everything but the fields a robot only knows of itself.
void expect_same_shared_state(ReplicaSnapshot a, ReplicaSnapshot b, RobotId joiner) {
  for (auto* s : {&a, &b}) {
    s->sender = 0;
    s->robots[joiner].position_step = 0;
    s->robots[joiner].hits_step = 0;
  }
  ASSERT_EQ(a.robots.size(), b.robots.size());
  for (std::size_t r = 0; r < a.robots.size(); ++r) {
    const RobotReplica& x = a.robots[r];
    const RobotReplica& y = b.robots[r];
    EXPECT_EQ(x.counts, y.counts) << "robot " << r;
    EXPECT_EQ(x.position.has_value(), y.position.has_value()) << "robot " << r;
    if (x.position && y.position) {
      EXPECT_EQ(*x.position, *y.position) << "robot " << r;
    }
    EXPECT_EQ(x.position_step, y.position_step) << "robot " << r;
    EXPECT_EQ(x.hits, y.hits) << "robot " << r;
    EXPECT_EQ(x.hits_step, y.hits_step) << "robot " << r;
    EXPECT_EQ(x.retired, y.retired) << "robot " << r;
    EXPECT_EQ(x.dead_since, y.dead_since) << "robot " << r;
    EXPECT_EQ(x.past_deaths, y.past_deaths) << "robot " << r;
    EXPECT_EQ(x.remaining, y.remaining) << "robot " << r;
    EXPECT_EQ(x.uncovered_sum, y.uncovered_sum) << "robot " << r;
    EXPECT_EQ(x.works_in, y.works_in) << "robot " << r;
    EXPECT_EQ(x.target_of, y.target_of) << "robot " << r;
  }
  EXPECT_EQ(a.owner, b.owner);
  EXPECT_EQ(a.sites, b.sites);
  EXPECT_EQ(a.blocked, b.blocked);
  EXPECT_EQ(a.known_targets.size(), b.known_targets.size());
  EXPECT_EQ(a.sightings.size(), b.sightings.size());
  EXPECT_EQ(a.trapping, b.trapping);
}

TEST(Rejoin, TheRestoredAgentHoldsItsPeersSharedStateAndComesBackAtTheStepAfterAnExchange) {
  const MissionConfig m = restart_mission(true, 3);
  const Step back = m.rejoin_step(m.restarts[0]);
  EXPECT_EQ(back, 51);  // exchange period 10: after the exchange of step 50
  InprocRun run(m);
  while (run.world().step() < back) run.step();
  const AgentCore& joiner = run.agent(2);
  ASSERT_TRUE(joiner.partitioned());
  EXPECT_EQ(joiner.coverage().digest(), run.agent(0).coverage().digest());
  expect_same_shared_state(joiner.snapshot(2), run.agent(0).snapshot(2), 2);
  // The old incarnation's claims for steps it was dead are stale, the new one's are not.
  EXPECT_EQ(run.agent(1).dead_at(2, 20), Step{15});
  while (run.world().step() < back + 10) run.step();  // one exchange after its return
  EXPECT_EQ(run.agent(1).dead_at(2, 20), Step{15});
  EXPECT_FALSE(run.agent(1).dead_at(2, back).has_value());
  EXPECT_FALSE(run.agent(1).dead_at(2, 14).has_value());
  EXPECT_EQ(run.agent(2).coverage().digest(), run.agent(1).coverage().digest());
  EXPECT_EQ(run.world().live_robots().size(), 4u);
}

TEST(Rejoin, ARestartedRobotHelpsCoverTheFieldBothWays) {
  for (const bool hand_over : {false, true}) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      MissionConfig m = restart_mission(hand_over, seed);
      const RunSummary s = run_inproc(m);
      m.restarts.clear();
      const RunSummary killed_only = run_inproc(m);
      EXPECT_TRUE(s.full_coverage) << "seed " << seed << " hand over " << hand_over;
      // Back at step 51 of about 200, it works: the field is covered sooner than without
      // it (165..193 steps against 205..218 here).
      ASSERT_TRUE(s.steps_to_full_coverage && killed_only.steps_to_full_coverage);
      EXPECT_LT(*s.steps_to_full_coverage, *killed_only.steps_to_full_coverage) << "seed " << seed;
      EXPECT_EQ(s.live_robots, 4);
      ASSERT_EQ(s.rejoins.count(2), 1u);
      EXPECT_EQ(s.rejoins.at(2), 51);
      ASSERT_EQ(s.failures.size(), 1u);
      EXPECT_EQ(s.failures[0].kind, "kill");
    }
  }
}

TEST(Rejoin, AStoppedRobotComesBackAsANewIncarnationAfterItsStop) {
  MissionConfig m = restart_mission(true, 2);
  m.restarts.clear();
  m.failures = {FailureSpec{2, 15, FailureSpec::Kind::kStop, 20}};  // goes on at step 35
  EXPECT_EQ(m.rejoin_of(2), Step{41});  // after the exchange of step 40
  const RunSummary s = run_inproc(m);
  EXPECT_TRUE(s.full_coverage);
  ASSERT_EQ(s.rejoins.count(2), 1u);
  EXPECT_EQ(s.rejoins.at(2), 41);
  EXPECT_EQ(s.live_robots, 4);
  EXPECT_EQ(s.replica_splits, 0);
}

TEST(Rejoin, ASnapshotThatDoesNotFitIsRefused) {
  const MissionConfig m = restart_mission(true, 1);
  InprocRun run(m);
  while (run.world().step() < 41) run.step();  // after the exchange of step 40
  const ReplicaSnapshot good = run.agent(0).snapshot(2);
  auto refused = [&](ReplicaSnapshot s, RobotId self = 2) {
    AgentCore fresh(m, self);
    EXPECT_THROW(fresh.restore(s), std::invalid_argument);
  };
  refused(good, 1);  // for robot 2, not 1
  ReplicaSnapshot s = good;
  s.owner.pop_back();
  refused(s);
  s = good;
  s.owner[0] = 99;
  refused(s);
  s = good;
  s.robots[1].counts.emplace_back(1000000, 1);
  refused(s);
  s = good;
  s.robots[1].remaining += 1;  // counts and cell work disagree
  refused(s);
  s = good;
  s.robots[2].dead_since.reset();  // robot 2 alive in it: nothing to rejoin
  refused(s);
  s = good;
  s.robots.pop_back();
  refused(s);
  AgentCore fresh(m, 2);
  fresh.restore(good);
  EXPECT_THROW(fresh.restore(good), std::logic_error);  // only a fresh agent restores
}

TEST(Rejoin, AFullStateDeltaCarriesEveryOwnCounterAPlainOneOnlyTheNewOnes) {
  const MissionConfig m = restart_mission(false, 1);
  InprocRun run(m);
  while (run.world().step() < 31) run.step();  // after the exchange of step 30
  const ReplicaSnapshot snapshot = run.agent(0).snapshot(2);
  ASSERT_FALSE(snapshot.robots[2].counts.empty());  // robot 2 worked until step 15
  for (const bool full : {false, true}) {
    AgentCore restarted(m, 2);
    restarted.restore(snapshot);
    const CoverageDelta d = restarted.take_delta(full);
    if (full) {
      EXPECT_EQ(d.counts, snapshot.robots[2].counts);
    } else {
      EXPECT_TRUE(d.counts.empty());  // nothing new since the snapshot
    }
  }
}

TEST(SnapshotCodec, RoundTripsExactlyAndRefusesBadBytesSayingWhy) {
  MissionConfig m = restart_mission(true, 2);
  m.trapping.enabled = true;
  InprocRun run(m);
  while (run.world().step() < 41) run.step();
  const ReplicaSnapshot original = run.agent(0).snapshot(2);
  const auto bytes = encode_snapshot(original);
  const DecodedSnapshot decoded = decode_snapshot(bytes, 4);
  ASSERT_TRUE(decoded.value) << decoded.error;
  expect_same_shared_state(*decoded.value, original, 2);
  EXPECT_EQ(decoded.value->step, original.step);
  EXPECT_EQ(decoded.value->robots[2].dead_since, Step{15});
  AgentCore fresh(m, 2);
  fresh.restore(*decoded.value);  // what crossed the wire restores as the original does
  EXPECT_EQ(fresh.coverage().digest(), run.agent(0).coverage().digest());

  auto error_of = [](const std::vector<std::uint8_t>& b, int robots = 4) {
    const DecodedSnapshot d = decode_snapshot(b, robots);
    EXPECT_FALSE(d.value);
    return d.error;
  };
  EXPECT_NE(error_of({0xff, 0xff, 0xff}).find("no snapshot.proto Replica"), std::string::npos);
  EXPECT_NE(error_of(bytes, 5).find("4 robots, the mission has 5"), std::string::npos);
  ReplicaSnapshot bad = original;
  bad.robots[1].counts = {{5, 1}, {3, 1}};
  EXPECT_NE(error_of(encode_snapshot(bad)).find("robots[1].cells not strictly increasing"), std::string::npos);
  bad = original;
  bad.robots[3].position = Vec2(std::nan(""), 1.0);
  EXPECT_NE(error_of(encode_snapshot(bad)).find("robots[3].position is not finite"), std::string::npos);
  bad = original;
  bad.owner[7] = 9;
  EXPECT_NE(error_of(encode_snapshot(bad)).find("owner 9 out of range"), std::string::npos);
  bad = original;
  bad.known_targets.push_back(TargetReport{7, 6, 3, Vec2(1.0, 1.0)});
  EXPECT_NE(error_of(encode_snapshot(bad)).find("known_targets"), std::string::npos);
}

}  // namespace
}  // namespace swarm
