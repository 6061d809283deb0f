// Properties of one BC step (Algorithm 1, Eqs. 2-7).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "agent/core/bc_controller.hpp"
#include "agent/core/controller_kit.hpp"
#include "agent/core/coverage_replica.hpp"
#include "agent/core/lanes.hpp"
#include "common/grid.hpp"
#include "common/rng.hpp"

namespace swarm {
namespace {

struct Fixture {
  Grid grid{FieldSpec{10.0, 10.0}, 1.0};
  CoverageReplica coverage{1, grid.cell_count()};
  std::vector<std::uint8_t> all{std::vector<std::uint8_t>(static_cast<std::size_t>(grid.cell_count()), 1)};
  RandomStream rng = make_stream(1, 0);

  ControllerInput input(const Vec2& p) {
    ControllerInput in;
    in.pose.position = p;
    in.coverage = &coverage;
    in.area.own_cell = &all;
    in.area.own_uncovered = grid.cell_count() - coverage.covered_cells();
    in.max_speed = 1.0;
    return in;
  }
  void cover_all_but(std::initializer_list<CellIndex> keep) {
    for (CellIndex c = 0; c < static_cast<CellIndex>(grid.cell_count()); ++c) {
      if (std::find(keep.begin(), keep.end(), c) == keep.end()) coverage.add_visit(0, c);
    }
  }
};

TEST(Repulsion, SumOfUnitVectorsAwayFromNeighbours) {
  const Vec2 d = repulsion({Vec2(1.0, 0.0), Vec2(0.0, 2.0)});
  EXPECT_NEAR(d.x(), -1.0, 1e-12);
  EXPECT_NEAR(d.y(), -1.0, 1e-12);
  EXPECT_NEAR(repulsion({Vec2(1.0, 0.0), Vec2(-3.0, 0.0)}).norm(), 0.0, 1e-12);  // symmetric pair cancels
  EXPECT_EQ(repulsion({Vec2(0.0, 0.0)}), Vec2(0.0, 0.0));                        // coincident skipped
}

TEST(KeepClearance, EveryConstraintHoldsInACrowd) {
  // Random crowds of up to 8 neighbours and 2 targets around a robot that wants a full
  // step: after the correction the step closes at most half the gap beyond the clearance
  // toward each of them (one pass per set in turn used to leave some broken).
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<Vec2> neighbours;
    std::vector<Vec2> targets;
    const int n = 1 + trial % 8;
    while (static_cast<int>(neighbours.size()) < n) {
      const Vec2 o(0.8 * u(gen), 0.8 * u(gen));
      if (o.norm() > 0.15) neighbours.push_back(o);
    }
    for (int t = 0; t < trial % 3; ++t) {
      const Vec2 o(0.8 * u(gen), 0.8 * u(gen));
      if (o.norm() > 0.2) targets.push_back(o);
    }
    const Vec2 wanted = Vec2(u(gen), u(gen)).normalized() * 1.13;
    std::vector<ClearancePlane> planes;
    add_half_gap_planes(planes, neighbours, 0.15);
    add_half_gap_planes(planes, targets, 0.2);
    const Vec2 v = keep_clearance(wanted, planes);
    for (const Vec2& o : neighbours) {
      EXPECT_LE(v.dot(o.normalized()), 0.5 * (o.norm() - 0.15) + 1e-9) << "trial " << trial;
    }
    for (const Vec2& o : targets) EXPECT_LE(v.dot(o.normalized()), 0.5 * (o.norm() - 0.2) + 1e-9) << "trial " << trial;
    EXPECT_LE(v.norm(), wanted.norm() + 1e-9);
  }
}

TEST(KeepClearance, MotionAwayOrPastIsLeftAsItIs) {
  const std::vector<Vec2> ahead{Vec2(0.5, 0.0)};
  EXPECT_EQ(keep_clearance(Vec2(-1.0, 0.3), ahead, 0.15), Vec2(-1.0, 0.3));
  EXPECT_EQ(keep_clearance(Vec2(0.0, 1.0), ahead, 0.15), Vec2(0.0, 1.0));
  // Straight at it: half the gap beyond the clearance.
  EXPECT_NEAR(keep_clearance(Vec2(1.0, 0.0), ahead, 0.15).x(), 0.175, 1e-12);
}

TEST(KeepClearance, TheFieldsEdgeCutsNoStepTowardANeighbour) {
  // A robot 0.02 m below the top edge of a 20 x 20 field, a neighbour 0.3 m left and
  // 0.25 m below it; the robot wants up and to the left. The half-gap plane allows that
  // (going up earns room), but the wall takes the upward part away: the robot would slide
  // left, 0.33 m toward the neighbour against an allowed 0.12 m.
  const FieldSpec field{20.0, 20.0};
  const Vec2 position(10.0, 19.98);
  const Vec2 neighbour(-0.3, -0.25);
  const double clearance = 0.15;
  const Vec2 wanted(-0.45, 0.6);
  const Vec2 toward = neighbour.normalized();
  const double allowed = 0.5 * (neighbour.norm() - clearance);
  auto wall = [&](const Vec2& v) {
    return Vec2((position + v).cwiseMax(Vec2(0.0, 0.0)).cwiseMin(Vec2(field.width, field.height)) - position);
  };
  std::vector<ClearancePlane> planes;
  add_half_gap_planes(planes, {neighbour}, clearance);
  const Vec2 robots_only = keep_clearance(wanted, planes);
  ASSERT_LE(robots_only.dot(toward), allowed + 1e-12);
  EXPECT_GT(wall(robots_only).dot(toward), allowed + 0.2);  // what the wall made of it
  add_field_edge_planes(planes, position, field);
  const Vec2 v = keep_clearance(wanted, planes);
  EXPECT_TRUE(field.contains(Vec2(position + v)));
  EXPECT_LE(v.dot(toward), allowed + 1e-9);
  EXPECT_LE(wall(v).dot(toward), allowed + 1e-9);
  EXPECT_LT(v.x(), -0.05);  // it still moves left, as far as the neighbour allows
}

TEST(KeepClearance, BacksOffABodyComingAtTheRobot) {
  // A target 0.3 m ahead coming at 0.2 m per step: the robot, which wanted to hold still,
  // backs off so the centres stay 0.2 m apart after the step (0.3 - 0.2 - 0.2 = -0.1).
  std::vector<ClearancePlane> planes;
  add_moving_body_planes(planes, {MovingBody{Vec2(0.3, 0.0), Vec2(-0.2, 0.0)}}, 0.2, 0.25);
  const Vec2 v = keep_clearance(Vec2(0.0, 0.0), planes);
  EXPECT_NEAR(v.x(), -0.1, 1e-12);
  EXPECT_NEAR(v.y(), 0.0, 1e-12);
  // Going away at 0.2 m per step, it may follow up to the whole gap plus its motion.
  planes.clear();
  add_moving_body_planes(planes, {MovingBody{Vec2(0.3, 0.0), Vec2(0.2, 0.0)}}, 0.2, 0.25);
  EXPECT_NEAR(keep_clearance(Vec2(1.0, 0.0), planes).x(), 0.3, 1e-12);
  // First reading, motion unknown: the gap less what the fastest target closes in a step.
  planes.clear();
  add_moving_body_planes(planes, {MovingBody{Vec2(1.2, 0.0), std::nullopt}}, 0.2, 0.25);
  EXPECT_NEAR(keep_clearance(Vec2(1.0, 0.0), planes).x(), 0.75, 1e-12);
}

TEST(KeepClearance, RobotsThatSenseEachOtherNeverMeetAtFullSpeed) {
  // Any two robots within the auto proximity range 2 V + c that both head straight for
  // the same point at full speed V end the step at least c apart (the half-gap rule),
  // and two farther apart cannot get closer than c.
  const double v_max = 1.13;
  const double c = 0.15;
  const double range = 2.0 * v_max + c;
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> angle(-3.14159, 3.14159);
  std::uniform_real_distribution<double> dist(0.2, range);
  for (int trial = 0; trial < 5000; ++trial) {
    const Vec2 meet(0.0, 0.0);
    const double a = angle(gen);
    const double b = angle(gen);
    const Vec2 p = Vec2(std::cos(a), std::sin(a)) * dist(gen);
    const Vec2 q = Vec2(std::cos(b), std::sin(b)) * dist(gen);
    if ((p - q).norm() < c || (p - q).norm() > range) continue;
    auto step = [&](const Vec2& self, const Vec2& other) {
      const Vec2 to = meet - self;
      const Vec2 wanted = to.norm() > v_max ? Vec2(to.normalized() * v_max) : to;
      return self + keep_clearance(wanted, {Vec2(other - self)}, c);
    };
    const Vec2 p1 = step(p, q);
    const Vec2 q1 = step(q, p);
    EXPECT_GE((p1 - q1).norm(), c - 1e-9) << "trial " << trial;
  }
}

TEST(BcController, MovesTowardTheNearestUncoveredCell) {
  Fixture f;
  f.cover_all_but({f.grid.index(7, 2)});
  BcController bc(BcParams{}, f.grid);
  const auto out = bc.step(f.input(Vec2(2.5, 2.5)), f.rng);
  ASSERT_TRUE(out.goal);
  EXPECT_EQ(*out.goal, f.grid.index(7, 2));
  EXPECT_NEAR(out.command.velocity.x(), 1.0, 1e-12);  // full speed along +x
  EXPECT_NEAR(out.command.velocity.y(), 0.0, 1e-12);
}

TEST(NearestUncovered, TheLaneToSweepFirstIsEnteredAtItsNearerEnd) {
  // A 20 x 10 m field of cells of sqrt(2) R: on lane 2 the nearest uncovered cell lies
  // beside the robot, but the lane's nearer end is its west end; the lane of the sweep
  // order is taken before a nearer lane.
  const double range = 0.8;
  const Grid grid(FieldSpec{20.0, 10.0}, std::sqrt(2.0) * range);
  const Lanes lanes(grid, true, range);
  CoverageReplica coverage(1, grid.cell_count());
  std::vector<std::uint8_t> own(grid.cell_count(), 1);
  SearchArea area{&own, static_cast<int>(grid.cell_count()), true, false, nullptr, 0, LaneRun{2, 0, grid.cols() - 1}};
  const Vec2 from(7.0, lanes.line(2));
  const auto goals = nearest_uncovered(grid, lanes, coverage, area, from, 1e-9);
  ASSERT_FALSE(goals.empty());
  for (CellIndex g : goals) {
    EXPECT_EQ(grid.col_of(g), 0);
    EXPECT_EQ(lanes.lane_of(g), 2);
  }
  // From near the east end: the east end.
  const auto east = nearest_uncovered(grid, lanes, coverage, area, Vec2(15.0, lanes.line(1)), 1e-9);
  ASSERT_FALSE(east.empty());
  EXPECT_EQ(grid.col_of(east.front()), grid.cols() - 1);
  EXPECT_EQ(lanes.lane_of(east.front()), 2);
  // Without a lane to sweep first: the nearest cell, on the robot's own lane.
  area.first_run.reset();
  const auto nearest = nearest_uncovered(grid, lanes, coverage, area, from, 1e-9);
  ASSERT_EQ(nearest.size(), 1u);  // the robot's own column (on a one-row lane or not)
  EXPECT_EQ(grid.col_of(nearest.front()), grid.col_at(from.x()));
  // The lane's cells all covered: every lane again.
  for (int row = lanes.rows(2).first; row <= lanes.rows(2).second; ++row) {
    for (int col = 0; col < grid.cols(); ++col) coverage.add_visit(0, grid.index(col, row));
  }
  area.first_run = LaneRun{2, 0, grid.cols() - 1};
  EXPECT_FALSE(nearest_uncovered(grid, lanes, coverage, area, from, 1e-9).empty());
}

TEST(BcController, StopsAtTheGoalInsteadOfOvershooting) {
  Fixture f;
  f.cover_all_but({f.grid.index(3, 2)});
  BcController bc(BcParams{}, f.grid);
  const auto out = bc.step(f.input(Vec2(3.2, 2.5)), f.rng);
  EXPECT_NEAR(out.command.velocity.norm(), 0.3, 1e-12);  // min(b, distance), Eq. 2
}

TEST(BcController, KeepsStraightWhenTheHeadingLeadsToANearestCell) {
  Fixture f;
  BcParams p;
  p.frontier_bias = false;
  // Step 1: only (8,5) is uncovered, so the robot at (5.5,5.5) heads +x and moves 1 m.
  f.cover_all_but({f.grid.index(8, 5)});
  // Step 2 sees another map: (3,5) and (9,5) are both 3 m away from (6.5,5.5).
  CoverageReplica tie(1, f.grid.cell_count());
  for (CellIndex c = 0; c < static_cast<CellIndex>(f.grid.cell_count()); ++c) {
    if (c != f.grid.index(3, 5) && c != f.grid.index(9, 5)) tie.add_visit(0, c);
  }
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    BcController bc(p, f.grid);
    RandomStream rng = make_stream(seed, 0);
    const auto first = bc.step(f.input(Vec2(5.5, 5.5)), rng);
    ASSERT_NEAR(first.command.velocity.x(), 1.0, 1e-12);
    auto in = f.input(Vec2(6.5, 5.5));
    in.coverage = &tie;
    in.area.own_uncovered = 2;
    const auto second = bc.step(in, rng);
    ASSERT_TRUE(second.goal);
    EXPECT_EQ(*second.goal, f.grid.index(9, 5)) << "seed " << seed;
    EXPECT_EQ(second.mode, BcController::kModeStraight);
  }
  // Without a heading the tie is broken at random: both cells get picked.
  std::set<CellIndex> picked;
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    BcController bc(p, f.grid);
    RandomStream rng = make_stream(seed, 0);
    auto in = f.input(Vec2(6.5, 5.5));
    in.coverage = &tie;
    picked.insert(*bc.step(in, rng).goal);
  }
  EXPECT_EQ(picked.size(), 2u);
}

TEST(BcController, LeavesALocalOptimumWithAGaussianTurn) {
  Fixture f;
  f.cover_all_but({f.grid.index(8, 5)});
  BcController bc(BcParams{}, f.grid);
  auto in = f.input(Vec2(2.5, 5.5));
  const auto first = bc.step(in, f.rng);
  EXPECT_NE(first.mode, BcController::kModeEscape);
  // The robot did not move (blocked): the next step is a random turn off the straight line.
  const auto second = bc.step(in, f.rng);
  EXPECT_EQ(second.mode, BcController::kModeEscape);
  EXPECT_GT(std::abs(second.command.velocity.y()), 1e-9);
  EXPECT_LE(second.command.velocity.norm(), 1.0 + 1e-12);
}

TEST(BcController, ARobotHeldBackByANeighbourInItsWayTurns) {
  // Head-on: the neighbour sits right ahead at the clearance distance, so the clearance
  // lets the robot take no step toward its goal. Without counting that as "stuck" (the
  // robot commands nothing, so it never "fails to move") both would wait for ever.
  Fixture f;
  f.cover_all_but({f.grid.index(8, 5)});
  BcParams p;
  p.a = 0.0;  // no repulsion: only the clearance holds it back
  BcController bc(p, f.grid);
  auto in = f.input(Vec2(2.5, 5.5));
  in.robot_clearance = 0.15;
  in.neighbour_offsets = {Vec2(0.15, 0.0)};
  in.robots = {SensedRobot{Vec2(0.15, 0.0), false}};
  const auto first = bc.step(in, f.rng);
  EXPECT_NEAR(first.command.velocity.x(), 0.0, 1e-12);  // held back
  EXPECT_NE(first.mode, BcController::kModeEscape);
  const auto second = bc.step(in, f.rng);  // it did not move
  EXPECT_EQ(second.mode, BcController::kModeEscape);
  EXPECT_GT(std::abs(second.command.velocity.y()), 1e-9);  // sideways, past the neighbour
}

TEST(BcController, SpeedIsClampedWithRepulsion) {
  Fixture f;
  f.cover_all_but({f.grid.index(9, 5)});
  BcParams p;
  p.a = 5.0;  // strong repulsion pushing along +x as well
  BcController bc(p, f.grid);
  auto in = f.input(Vec2(2.5, 5.5));
  in.neighbour_offsets = {Vec2(-0.5, 0.0)};
  const auto out = bc.step(in, f.rng);
  EXPECT_NEAR(out.command.velocity.norm(), 1.0, 1e-12);
}

TEST(BcController, HoldsStillWhenEverythingIsCovered) {
  Fixture f;
  f.cover_all_but({});
  BcController bc(BcParams{}, f.grid);
  const auto out = bc.step(f.input(Vec2(2.5, 5.5)), f.rng);
  EXPECT_FALSE(out.goal);
  EXPECT_EQ(out.command.velocity, Vec2(0.0, 0.0));
}

}  // namespace
}  // namespace swarm
