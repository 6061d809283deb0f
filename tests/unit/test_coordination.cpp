// The wall-clock coordination rule (docs/coordination.md): agents whose replicas disagree
// for a while (different rosters, different views of who is alive, deltas in any order,
// lost or twice) hold the same owners once their replicas agree, and then every uncovered
// cell is in exactly one robot's search area.
#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <random>

#include "agent/core/agent_core.hpp"
#include "common/cell_owners.hpp"
#include "common/link_model.hpp"
#include "idl/proto/scenario_loader.hpp"

namespace swarm {
namespace {

MissionConfig wall_mission(int robots) {
  MissionConfig m = default_scenario();
  m.field = FieldSpec{20.0, 16.0};
  m.robots.count = robots;
  m.clock.mode = ClockSpec::Mode::kWall;
  m.lockstep.exchange_period = 1;  // every frame an exchange: decide() rebalances each time
  return m;
}

SensingFrame frame_at(RobotId robot, Step step, const Vec2& p) {
  SensingFrame f;
  f.robot = robot;
  f.step = step;
  f.odometry.position = p;
  return f;
}

const std::vector<Vec2> kStarts{Vec2(2.0, 2.0), Vec2(18.0, 3.0), Vec2(3.0, 14.0), Vec2(17.0, 13.0)};

std::vector<PeerState> states_of(const std::vector<RobotId>& ids) {
  std::vector<PeerState> out;
  for (RobotId i : ids) out.push_back(PeerState{i, 0, Pose2{kStarts[i], 0.0}, AgentMode::kSearching});
  return out;
}

/// Every uncovered, unblocked cell lies in exactly one agent's search area.
void expect_one_robot_per_uncovered_cell(const std::deque<AgentCore>& cores) {
  const auto& coverage = cores.front().coverage();
  std::vector<int> holders(coverage.cell_count(), 0);
  for (const auto& core : cores) {
    const SearchArea area = core.work_area().search_area(true, false);
    ASSERT_NE(area.own_cell, nullptr);
    for (std::size_t c = 0; c < holders.size(); ++c) holders[c] += (*area.own_cell)[c];
  }
  for (std::size_t c = 0; c < holders.size(); ++c) {
    if (coverage.covered(static_cast<CellIndex>(c))) continue;
    EXPECT_EQ(holders[c], 1) << "cell " << c;
  }
}

TEST(WorkAreaWallRule, OwnersAreTheNearestIncludedSiteWhateverHappenedBefore) {
  const Grid grid(FieldSpec{20.0, 16.0}, 0.8 * std::sqrt(2.0));
  const CoverageReplica coverage(4, grid.cell_count());
  WorkArea a(grid, 0, 4), b(grid, 1, 4);
  a.partition(kStarts, coverage);
  b.partition(kStarts, coverage);
  const std::vector<std::optional<Vec2>> positions(kStarts.begin(), kStarts.end());
  // a saw robot 3 die and come back, then robot 2 die; b saw robot 2 die only.
  a.assign_owners(kStarts, {false, false, false, true}, positions, coverage, true);
  a.assign_owners(kStarts, {false, false, false, false}, positions, coverage, true);
  EXPECT_EQ(a.owner(), nearest_site_of_cells(grid, kStarts));  // robot 3 got its cells back
  a.assign_owners(kStarts, {false, false, true, false}, positions, coverage, true);
  b.assign_owners(kStarts, {false, false, true, false}, positions, coverage, true);
  EXPECT_EQ(a.owner(), b.owner());
  EXPECT_EQ(std::count(a.owner().begin(), a.owner().end(), 2), 0);
  int total = 0;
  for (RobotId j = 0; j < 4; ++j) total += a.remaining(j);
  EXPECT_EQ(total, static_cast<int>(grid.cell_count()));
  // Everyone excluded: nothing changes (no owner to give cells to).
  const auto before = a.owner();
  a.assign_owners(kStarts, {true, true, true, true}, positions, coverage, true);
  EXPECT_EQ(a.owner(), before);
}

TEST(WallCoordination, ReplicasThatDisagreeConvergeToOneRobotPerUncoveredCell) {
  const MissionConfig m = wall_mission(4);
  std::deque<AgentCore> cores;
  for (RobotId i = 0; i < 4; ++i) cores.emplace_back(m, i);
  for (RobotId i = 0; i < 4; ++i) cores[i].observe(frame_at(i, 0, kStarts[i]));
  // Different rosters at the start-up deadline.
  cores[0].partition(states_of({0, 1, 2, 3}));
  cores[1].partition(states_of({0, 1}));
  cores[2].partition(states_of({1, 2, 3}));
  cores[3].partition(states_of({3}));
  // Different views of who is alive: robot 0 holds robot 3 dead, robot 3 knows only itself.
  cores[0].set_live({0, 1, 2});
  cores[1].set_live({0, 1});
  cores[2].set_live({1, 2, 3});
  cores[3].set_live({3});
  EXPECT_NE(cores[0].work_area().owner(), cores[1].work_area().owner());
  // They move apart (steps with gaps: each robot's own clock) and cover on their own.
  for (RobotId i = 0; i < 4; ++i) {
    const Vec2 to = kStarts[i] + Vec2(i % 2 == 0 ? 2.5 : -2.5, 0.0);
    cores[i].observe(frame_at(i, 3 + i, to));
  }
  // While they disagree two of them may hold the same cell: robot 3 holds them all.
  EXPECT_EQ(cores[3].own_uncovered() + static_cast<int>(cores[3].coverage().covered_cells()),
            static_cast<int>(cores[3].coverage().cell_count()));
  // The link heals: every start reaches everyone, the leases agree, and the deltas come in
  // any order, some twice.
  std::vector<CoverageDelta> deltas;
  for (auto& core : cores) deltas.push_back(core.take_delta(true));
  std::mt19937 shuffle(7);
  for (RobotId i = 0; i < 4; ++i) {
    for (const auto& s : states_of({0, 1, 2, 3})) cores[i].take_in(s);
    cores[i].set_live({0, 1, 2, 3});
    auto order = deltas;
    order.push_back(deltas[(i + 1) % 4]);  // a duplicate
    std::shuffle(order.begin(), order.end(), shuffle);
    for (const auto& d : order) {
      if (d.robot != i) cores[i].merge(d);
    }
  }
  for (RobotId i = 0; i < 4; ++i) {
    cores[i].observe(frame_at(i, 9 + 2 * i, kStarts[i] + Vec2(i % 2 == 0 ? 2.5 : -2.5, 0.0)));
    cores[i].decide();  // an exchange frame: the work-sharing assignment from the agreed replica
  }
  for (RobotId i = 1; i < 4; ++i) {
    EXPECT_EQ(cores[i].coverage().digest(), cores[0].coverage().digest());
    EXPECT_EQ(cores[i].work_area().owner(), cores[0].work_area().owner());
    EXPECT_EQ(cores[i].work_area().assignment().works_in, cores[0].work_area().assignment().works_in);
  }
  EXPECT_EQ(cores[0].work_area().owner(), nearest_site_of_cells(Grid(m.field, m.grid_length()), kStarts));
  expect_one_robot_per_uncovered_cell(cores);
}

TEST(WallCoordination, ARobotWhoseLeaseExpiresIsTakenOverAndGetsItsCellsBackWhenItReturns) {
  const MissionConfig m = wall_mission(4);
  std::deque<AgentCore> cores;
  for (RobotId i = 0; i < 4; ++i) cores.emplace_back(m, i);
  for (RobotId i = 0; i < 4; ++i) {
    cores[i].observe(frame_at(i, 0, kStarts[i]));
    cores[i].partition(states_of({0, 1, 2, 3}));
  }
  const Grid grid(m.field, m.grid_length());
  const auto voronoi = nearest_site_of_cells(grid, kStarts);
  // Robot 2's radio drops: the others take its cells over; it, alone, takes all.
  for (RobotId i : std::vector<RobotId>{0, 1, 3}) cores[i].set_live({0, 1, 3});
  cores[2].set_live({2});
  for (RobotId i : std::vector<RobotId>{0, 1, 3}) {
    EXPECT_EQ(std::count(cores[i].work_area().owner().begin(), cores[i].work_area().owner().end(), 2), 0);
  }
  EXPECT_EQ(cores[2].own_uncovered(), static_cast<int>(grid.cell_count()) - static_cast<int>(cores[2].coverage().covered_cells()));
  // Back: no restart, the same process; everyone holds the Voronoi partition again.
  for (RobotId i = 0; i < 4; ++i) {
    cores[i].set_live({0, 1, 2, 3});
    EXPECT_EQ(cores[i].work_area().owner(), voronoi) << "agent " << i;
  }
}

TEST(WallCoordination, StepsMayHaveGapsButNotGoBack) {
  const MissionConfig m = wall_mission(2);
  AgentCore core(m, 0);
  core.observe(frame_at(0, 4, kStarts[0]));
  core.observe(frame_at(0, 9, kStarts[0]));
  EXPECT_THROW(core.observe(frame_at(0, 9, kStarts[0])), std::invalid_argument);
  MissionConfig lockstep = m;
  lockstep.clock.mode = ClockSpec::Mode::kLockstep;
  AgentCore strict(lockstep, 0);
  strict.observe(frame_at(0, 0, kStarts[0]));
  EXPECT_THROW(strict.observe(frame_at(0, 2, kStarts[0])), std::invalid_argument);
  EXPECT_THROW(strict.take_in(states_of({1}).front()), std::logic_error);
}

TEST(WallCoordination, AcrossALostFrameOnlyTheNewPlaceCounts) {
  const MissionConfig m = wall_mission(2);
  const Grid grid(m.field, m.grid_length());
  const CellIndex between = *grid.cell_at(Vec2(7.0, 2.0));
  AgentCore gap(m, 0), steady(m, 0);
  gap.observe(frame_at(0, 4, Vec2(2.0, 2.0)));
  gap.observe(frame_at(0, 9, Vec2(12.0, 2.0)));  // frames 5..8 lost: the path is unknown
  steady.observe(frame_at(0, 4, Vec2(2.0, 2.0)));
  steady.observe(frame_at(0, 5, Vec2(12.0, 2.0)));
  EXPECT_FALSE(gap.coverage().covered(between));
  EXPECT_TRUE(steady.coverage().covered(between));
  EXPECT_TRUE(gap.coverage().covered(*grid.cell_at(Vec2(12.0, 2.0))));
}

TEST(WallCoordination, AnEStopIsNoMotorFailure) {
  // Robot 0 decides (it wants to move), then stands for 20 frames: with hold() each period
  // (the agent commanded zero, an e-stop) it stays well; without, its motors count as failed.
  for (const bool held : {true, false}) {
    const MissionConfig m = wall_mission(2);
    AgentCore core(m, 0);
    core.observe(frame_at(0, 1, kStarts[0]));
    core.partition(states_of({0, 1}));
    core.set_live({0, 1});
    ASSERT_GT(core.decide().command.velocity.norm(), 0.0);
    for (Step k = 2; k < 22; ++k) {
      if (held) core.hold();
      core.observe(frame_at(0, k, kStarts[0]));
    }
    EXPECT_EQ(core.mode() == AgentMode::kFailed, !held) << (held ? "held" : "not held");
  }
}

TEST(WallCoordination, AStartOutsideTheFieldIsRefused) {
  const MissionConfig m = wall_mission(2);
  AgentCore core(m, 0);
  core.observe(frame_at(0, 0, kStarts[0]));
  core.partition(states_of({0}));
  EXPECT_THROW(core.take_in(PeerState{1, 0, Pose2{Vec2(-5.0, 1.0), 0.0}, AgentMode::kSearching}), std::invalid_argument);
  EXPECT_THROW(core.take_in(PeerState{7, 0, Pose2{Vec2(5.0, 1.0), 0.0}, AgentMode::kSearching}), std::invalid_argument);
}

TEST(LinkModel, DropsItsShareSeededAndDeliversInOrderAfterTheLatency) {
  LinkModel<int> a(LinkSpec{50.0, 20.0}, 3, 1), b(LinkSpec{50.0, 20.0}, 3, 1), other(LinkSpec{50.0, 20.0}, 3, 2);
  std::vector<bool> kept_a, kept_b, kept_other;
  for (int i = 0; i < 5000; ++i) {
    kept_a.push_back(a.receive(i, 1.0));
    kept_b.push_back(b.receive(i, 1.0));
    kept_other.push_back(other.receive(i, 1.0));
  }
  EXPECT_EQ(kept_a, kept_b);       // the same seed and stream: the same losses
  EXPECT_NE(kept_a, kept_other);   // another receiver: other losses
  EXPECT_NEAR(static_cast<double>(a.dropped()) / 5000.0, 0.2, 0.02);
  EXPECT_TRUE(a.deliver(1.049).empty());
  const auto out = a.deliver(1.05);
  EXPECT_EQ(out.size(), 5000u - a.dropped());
  EXPECT_TRUE(std::is_sorted(out.begin(), out.end()));
  LinkModel<int> perfect(LinkSpec{}, 3, 1);
  for (int i = 0; i < 100; ++i) EXPECT_TRUE(perfect.receive(i, 0.0));
  EXPECT_EQ(perfect.deliver(0.0).size(), 100u);
}

}  // namespace
}  // namespace swarm
