// The parts AgentCore is wired from, each alone: the target tracker, the membership and
// the health monitor.
#include <gtest/gtest.h>

#include <cmath>

#include "agent/core/health_monitor.hpp"
#include "agent/core/membership.hpp"
#include "agent/core/target_tracker.hpp"
#include "agent/core/work_area.hpp"

namespace swarm {
namespace {

const FieldSpec kField{50.0, 40.0};

TEST(TargetTracker, KeepsTheEarliestReportWhateverTheOrder) {
  const TargetReport early{9, 3, 5, Vec2(1.0, 1.0)};
  const TargetReport tie{9, 1, 5, Vec2(1.1, 1.0)};
  const TargetReport late{9, 0, 8, Vec2(2.0, 1.0)};
  TargetTracker a(0, kField), b(0, kField);
  EXPECT_TRUE(a.merge_report(late));
  EXPECT_FALSE(a.merge_report(early));
  EXPECT_FALSE(a.merge_report(tie));
  for (const auto& r : {tie, early, late}) b.merge_report(r);
  EXPECT_EQ(a.known().at(9).reporter, 1);  // step 5, lowest reporter
  EXPECT_EQ(b.known().at(9).reporter, 1);
  EXPECT_EQ(a.known().at(9).step, 5u);
}

TEST(TargetTracker, SharedSightingsAreTheTwoLatestStepsAndPredictAtTheirVelocity) {
  TargetTracker t(0, kField);
  t.merge_sighting(TargetReport{4, 2, 10, Vec2(10.0, 10.0)});
  t.merge_sighting(TargetReport{4, 1, 20, Vec2(12.0, 10.0)});
  t.merge_sighting(TargetReport{4, 3, 30, Vec2(14.0, 11.0)});
  t.merge_sighting(TargetReport{4, 0, 30, Vec2(14.0, 12.0)});  // same step, lower reporter wins
  ASSERT_EQ(t.shared().at(4).size(), 2u);
  EXPECT_EQ(t.shared().at(4).begin()->first, 20u);
  EXPECT_EQ(t.last_shared(4).reporter, 0);
  // (14, 12) - (12, 10) over 10 steps.
  EXPECT_NEAR(t.shared_velocity(4).x(), 0.2, 1e-12);
  EXPECT_NEAR(t.shared_velocity(4).y(), 0.2, 1e-12);
  EXPECT_NEAR(t.predicted(4, 40).x(), 16.0, 1e-12);
  // At most kMaxPredictionSteps ahead, and never out of the field.
  EXPECT_NEAR(t.predicted(4, 30 + 500).x(), 14.0 + 0.2 * 100, 1e-9);
  t.merge_sighting(TargetReport{5, 0, 30, Vec2(49.0, 39.0)});
  t.merge_sighting(TargetReport{5, 0, 31, Vec2(49.5, 39.5)});
  EXPECT_EQ(t.predicted(5, 100).x(), kField.width);
  EXPECT_EQ(t.predicted(5, 100).y(), kField.height);
}

TEST(TargetTracker, SmoothedSightingsMoveByTheFiltersGainsOfTheResidual) {
  TargetTracker t(0, kField);
  t.smooth(0.5, 0.2);
  const Vec2 own(5.0, 5.0);
  // Steps 1 and 2 start the track: its velocity is their difference, 0.1 m per step.
  t.observe(1, own, {TargetOffset{1, Vec2(0.5, 0.0)}}, {});
  t.observe(2, own, {TargetOffset{1, Vec2(0.6, 0.0)}}, {});
  EXPECT_NEAR(t.velocity(1).x(), 0.1, 1e-12);
  // On its line a reading leaves the track as it is.
  t.observe(3, own, {TargetOffset{1, Vec2(0.7, 0.0)}}, {});
  EXPECT_NEAR(t.seen_now(1)->x(), 5.7, 1e-12);
  EXPECT_NEAR(t.velocity(1).x(), 0.1, 1e-12);
  // 4 cm beyond the prediction (5.8): the position takes half, the velocity a fifth.
  t.observe(4, own, {TargetOffset{1, Vec2(0.84, 0.0)}}, {});
  EXPECT_NEAR(t.seen_now(1)->x(), 5.82, 1e-12);
  EXPECT_NEAR(t.velocity(1).x(), 0.108, 1e-12);
  // A target missed for a step starts a new track.
  t.observe(5, own, {}, {});
  t.observe(6, own, {TargetOffset{1, Vec2(1.0, 0.0)}}, {});
  EXPECT_NEAR(t.seen_now(1)->x(), 6.0, 1e-12);
  EXPECT_THROW(t.smooth(0.0, 0.1), std::invalid_argument);
  EXPECT_THROW(t.smooth(0.5, 2.5), std::invalid_argument);
}

TEST(TargetTracker, OwnSightingsGoIntoTheDeltaFirstAndLatestAndLead) {
  TargetTracker t(2, kField);
  t.observe(7, Vec2(5.0, 5.0), {TargetOffset{1, Vec2(0.5, 0.0)}}, {});
  EXPECT_TRUE(t.leading());
  EXPECT_EQ(t.seen_now(1)->x(), 5.5);
  t.observe(8, Vec2(5.0, 5.0), {TargetOffset{1, Vec2(0.6, 0.0)}}, {});
  EXPECT_NEAR(t.velocity(1).x(), 0.1, 1e-12);  // its own two readings
  const auto reports = t.take_reports();
  ASSERT_EQ(reports.size(), 1u);  // reported once, at its first sighting
  EXPECT_EQ(reports[0].step, 7u);
  CoverageDelta d;
  t.add_own_sightings(d);
  ASSERT_EQ(d.sightings.size(), 2u);  // the first and the latest
  EXPECT_EQ(d.sightings[0].step, 7u);
  EXPECT_EQ(d.sightings[1].step, 8u);
  EXPECT_EQ(t.last_shared(1).step, 8u);  // merged here too, as the peers will
  CoverageDelta next;
  t.add_own_sightings(next);
  EXPECT_TRUE(next.sightings.empty());
  t.observe(9, Vec2(5.0, 5.0), {}, {});
  EXPECT_FALSE(t.seen_now(1));
}

TEST(TargetTracker, BodiesGetTheirVelocityFromTwoReadings) {
  TargetTracker t(0, kField);
  t.observe(1, Vec2(1.0, 1.0), {}, {TargetOffset{3, Vec2(1.0, 0.0)}});
  ASSERT_EQ(t.bodies().size(), 1u);
  EXPECT_FALSE(t.bodies()[0].velocity);
  t.observe(2, Vec2(1.5, 1.0), {}, {TargetOffset{3, Vec2(0.6, 0.0)}});
  ASSERT_TRUE(t.bodies()[0].velocity);
  EXPECT_NEAR(t.bodies()[0].velocity->x(), 0.1, 1e-12);  // from 2.0 to 2.1
  EXPECT_NEAR(t.velocity(3).x(), 0.1, 1e-12);
}

TEST(TargetTracker, ALostTargetIsSearchedForUntilANewerSighting) {
  TargetTracker t(0, kField);
  t.merge_sighting(TargetReport{6, 1, 100, Vec2(20.0, 20.0)});
  t.merge_sighting(TargetReport{6, 1, 110, Vec2(21.0, 20.0)});  // 0.1 m per step
  const Vec2 predicted = t.predicted(6, 200);
  // Not yet: seen 20 steps ago.
  EXPECT_FALSE(t.search_if_lost(6, 130, predicted, predicted, 1.5));
  // Unseen for 40 steps but far from where it should be: it goes there first.
  EXPECT_FALSE(t.search_if_lost(6, 150, predicted + Vec2(5.0, 0.0), predicted, 1.5));
  const auto search = t.search_if_lost(6, 150, predicted, predicted, 1.5);
  ASSERT_TRUE(search);
  EXPECT_EQ(search->centre, Vec2(21.0, 20.0));
  EXPECT_NEAR(search->radius, TargetTracker::kMinSearchRadius, 1e-12);  // 0.1 x 40 < 5
  // It keeps searching wherever it is, with a growing radius...
  const auto later = t.search_if_lost(6, 200, Vec2(0.0, 0.0), predicted, 1.5);
  ASSERT_TRUE(later);
  EXPECT_NEAR(later->radius, 0.1 * 90, 1e-9);
  // ...until someone sees it again.
  t.merge_sighting(TargetReport{6, 2, 205, Vec2(25.0, 20.0)});
  EXPECT_FALSE(t.search_if_lost(6, 206, Vec2(0.0, 0.0), t.predicted(6, 206), 1.5));
}

TEST(Membership, DeathsInIdOrderRevivalsAndOldIncarnations) {
  Membership m(4);
  std::vector<RobotId> died;
  const auto record = [&](RobotId j) { died.push_back(j); };
  m.set_live({0, 1, 2, 3}, 5, record);
  EXPECT_TRUE(died.empty());
  m.set_live({0, 2}, 10, record);
  EXPECT_EQ(died, (std::vector<RobotId>{1, 3}));
  EXPECT_TRUE(m.dead(1));
  EXPECT_EQ(m.dead_count(), 2u);
  EXPECT_EQ(*m.dead_since(3), 10u);
  m.retire(1);
  m.retire(3);
  EXPECT_TRUE(m.retired(3));
  m.set_live({0, 2, 3}, 40, record);  // robot 3 is back: a new incarnation
  EXPECT_FALSE(m.dead(3));
  EXPECT_FALSE(m.retired(3));
  EXPECT_EQ(m.dead_count(), 1u);
  ASSERT_EQ(m.past_deaths(3).size(), 1u);
  EXPECT_EQ(m.past_deaths(3)[0], (Membership::Death{10, 40}));
  // Its claims for steps it was dead come from its old incarnation.
  EXPECT_EQ(m.dead_at(3, 25), std::optional<Step>(10));
  EXPECT_FALSE(m.dead_at(3, 40));
  EXPECT_FALSE(m.dead_at(3, 9));
  EXPECT_EQ(m.dead_at(1, 500), std::optional<Step>(10));
  EXPECT_EQ(died.size(), 2u);  // nobody new died
  // A robot already retired (disabled) that dies is not retired again.
  m.retire(0);
  m.set_live({2, 3}, 50, record);
  EXPECT_EQ(died.size(), 2u);
  EXPECT_TRUE(m.dead(0));
}

TEST(Membership, RestoreTakesAPeersView) {
  Membership m(3);
  m.restore(1, true, Step{12}, {{3, 8}});
  EXPECT_TRUE(m.dead(1));
  EXPECT_TRUE(m.retired(1));
  EXPECT_EQ(m.dead_count(), 1u);
  EXPECT_EQ(m.dead_at(1, 5), std::optional<Step>(3));
  m.restore(1, false, std::nullopt, {});
  EXPECT_EQ(m.dead_count(), 0u);
}

TEST(HealthMonitor, MotorsFailAfterTenCommandedStepsWithoutMotion) {
  HealthMonitor h;
  for (int k = 0; k < HealthMonitor::kMotorFailureSteps - 1; ++k)
    h.observe_motion(Vec2(0.5, 0.0), Vec2(1, 1), Vec2(1, 1));
  EXPECT_FALSE(h.disabled());
  h.observe_motion(Vec2(0.5, 0.0), Vec2(1, 1), Vec2(1.2, 1));  // it moved: the count starts again
  for (int k = 0; k < HealthMonitor::kMotorFailureSteps - 1; ++k)
    h.observe_motion(Vec2(0.5, 0.0), Vec2(1, 1), Vec2(1, 1));
  EXPECT_FALSE(h.disabled());
  // Holding still on purpose is no failure.
  HealthMonitor resting;
  for (int k = 0; k < 50; ++k) resting.observe_motion(Vec2(0.0, 0.0), Vec2(1, 1), Vec2(1, 1));
  EXPECT_FALSE(resting.disabled());
  h.observe_motion(Vec2(0.5, 0.0), Vec2(1, 1), Vec2(1, 1));
  EXPECT_TRUE(h.disabled());
}

TEST(HealthMonitor, BlindAfterTwoExchangesWithAPeerBesideItUnseen) {
  HealthMonitor h;
  const std::vector<std::optional<Vec2>> positions{Vec2(0.0, 0.0), Vec2(1.0, 0.0), Vec2(30.0, 0.0)};
  const std::vector<Step> steps{10, 10, 10};
  const std::vector<bool> out{false, false, false};
  const std::vector<RangeBearing> sees_1{RangeBearing{1, 1.0, 0.0}};
  h.check_sensor(0, 10, Vec2(0.0, 0.0), positions, steps, out, sees_1, 2.0);
  EXPECT_FALSE(h.disabled());
  // Robot 1 beside it, by its own delta of this step, and not sensed: twice is blind.
  h.check_sensor(0, 10, Vec2(0.0, 0.0), positions, steps, out, {}, 2.0);
  EXPECT_FALSE(h.disabled());
  // A peer whose position is of another step, or out of the search, does not count.
  h.check_sensor(0, 11, Vec2(0.0, 0.0), positions, steps, out, {}, 2.0);
  h.check_sensor(0, 10, Vec2(0.0, 0.0), positions, steps, {false, true, false}, {}, 2.0);
  EXPECT_FALSE(h.disabled());
  h.check_sensor(0, 10, Vec2(0.0, 0.0), positions, steps, out, {}, 2.0);
  EXPECT_TRUE(h.disabled());
}

TEST(WorkArea, CountsFollowVisitsBlockedCellsAndHandOvers) {
  const Grid grid(FieldSpec{10.0, 10.0}, 1.0);  // 10 x 10 cells of 1 m
  CoverageReplica coverage(2, grid.cell_count());
  WorkArea area(grid, 0, 2);
  EXPECT_FALSE(area.partitioned());
  area.partition({Vec2(2.0, 5.0), Vec2(8.0, 5.0)}, coverage);  // the west half is robot 0's
  ASSERT_TRUE(area.partitioned());
  EXPECT_EQ(area.remaining(0), 50);
  EXPECT_EQ(area.remaining(1), 50);
  EXPECT_EQ(area.own_uncovered(), 50);
  EXPECT_EQ(area.works_in(), 0);
  EXPECT_NEAR(area.uncovered_sum(0).x() / 50.0, 2.5, 1e-12);  // the centroid of columns 0..4
  // A visit: the counts and the sum of centres go down.
  const CellIndex west = grid.index(1, 1);
  coverage.add_visit(0, west);
  area.note_covered(west);
  EXPECT_EQ(area.remaining(0), 49);
  EXPECT_EQ(area.own_uncovered(), 49);
  EXPECT_NEAR(area.uncovered_sum(0).x(), 125.0 - 1.5, 1e-9);
  // A blocked cell counts as done; its first visit later changes no work count.
  const CellIndex blocked = grid.index(2, 2);
  area.set_blocked({blocked}, coverage);
  EXPECT_EQ(area.remaining(0), 48);
  EXPECT_EQ(area.blocked_uncovered(), 1);
  coverage.add_visit(0, blocked);
  area.note_covered(blocked);
  EXPECT_EQ(area.blocked_uncovered(), 0);
  EXPECT_EQ(area.remaining(0), 48);
  // No longer blocked, but covered meanwhile: still done.
  area.set_blocked({}, coverage);
  EXPECT_EQ(area.remaining(0), 48);
  // Robot 1 dies: its cells are robot 0's, the only live robot left.
  area.hand_over(1, {false, true}, {Vec2(2.0, 5.0), std::nullopt}, coverage, false);
  EXPECT_EQ(area.remaining(0), 98);
  EXPECT_EQ(area.remaining(1), 0);
  EXPECT_EQ(area.own_uncovered(), 98);
  const SearchArea search = area.search_area(false, false);
  EXPECT_EQ(search.own_uncovered, 98);
  EXPECT_TRUE(search.elsewhere_when_done);  // no sharing: the paper's line 10
  EXPECT_EQ((*search.own_cell)[grid.index(9, 9)], 1);
}

TEST(WorkArea, TheBalancedPartitionGivesTheRobotInTheCornerItsShare) {
  // Starts at (1.2, 0.7) and (3.1, 3.4) on a 10 x 10 field: the Voronoi cell of the
  // corner robot holds 9 cells of 100; balanced by finishing time (1 cell per step), each
  // robot gets about half. (Starts on a diagonal through cell corners would leave whole
  // rows of cells equidistant, which change hands together: balance_partition's limit.)
  const Grid grid(FieldSpec{10.0, 10.0}, 1.0);
  CoverageReplica coverage(2, grid.cell_count());
  WorkArea voronoi(grid, 0, 2);
  voronoi.partition({Vec2(1.2, 0.7), Vec2(3.1, 3.4)}, coverage);
  EXPECT_EQ(voronoi.remaining(0), 9);
  WorkArea balanced(grid, 0, 2);
  const BalanceCosts costs;
  balanced.partition({Vec2(1.2, 0.7), Vec2(3.1, 3.4)}, coverage, &costs);
  EXPECT_NEAR(balanced.remaining(0), 50, 2);
  EXPECT_EQ(balanced.remaining(0) + balanced.remaining(1), 100);
  EXPECT_EQ(balanced.own_uncovered(), balanced.remaining(0));
}

TEST(WorkArea, TheOwnRegionIsSweptLaneAfterLaneFromTheEndNearerTheStart) {
  // Cells of sqrt(2) R with R = 0.8 on a 20 x 20 m field, robots at the bottom of the west
  // and the east half: robot 0 sweeps its lanes from lane 0 upward, one lane at a time.
  const double range = 0.8;
  const Grid grid(FieldSpec{20.0, 20.0}, std::sqrt(2.0) * range);
  const Lanes lanes(grid, true, range);
  CoverageReplica coverage(2, grid.cell_count());
  const BalanceCosts costs;
  WorkArea bottom(grid, 0, 2);
  bottom.sweep_by_lanes(lanes);
  bottom.partition({Vec2(5.0, 3.0), Vec2(15.0, 3.0)}, coverage, &costs);
  ASSERT_TRUE(bottom.search_area(false, false).first_run);
  EXPECT_EQ(bottom.search_area(false, false).first_run->lane, 0);
  // Lane 0's own cells covered: lane 1 is next.
  for (int row = lanes.rows(0).first; row <= lanes.rows(0).second; ++row) {
    for (int col = 0; col < grid.cols(); ++col) {
      const CellIndex c = grid.index(col, row);
      if (!bottom.search_area(false, false).own_cell->at(c)) continue;
      coverage.add_visit(0, c);
      bottom.note_covered(c);
    }
  }
  EXPECT_EQ(bottom.search_area(false, false).first_run->lane, 1);
  // Started near the top: from the top lane down.
  CoverageReplica fresh(2, grid.cell_count());
  WorkArea top(grid, 0, 2);
  top.sweep_by_lanes(lanes);
  top.partition({Vec2(5.0, 18.0), Vec2(15.0, 18.0)}, fresh, &costs);
  EXPECT_EQ(top.search_area(false, false).first_run->lane, lanes.count() - 1);
  // Without sweep_by_lanes (the Voronoi partition of the paper) there is no order.
  WorkArea voronoi(grid, 0, 2);
  voronoi.partition({Vec2(5.0, 3.0), Vec2(15.0, 3.0)}, fresh);
  EXPECT_FALSE(voronoi.search_area(false, false).first_run);
}

TEST(WorkArea, ADeadRobotsCellsAreBalancedAmongTheLiveByTheirWorkLeft) {
  // Three robots along a 30 x 10 field of 1 m cells. Robot 1 (the middle) dies with its
  // region uncovered; robot 0 has covered most of its own region, robot 2 none of its.
  // The nearest-start rule splits the middle at its bisectors; the balance gives robot
  // 0, with less work left, the larger part.
  const Grid grid(FieldSpec{30.0, 10.0}, 1.0);
  CoverageReplica coverage(3, grid.cell_count());
  const std::vector<Vec2> sites{Vec2(5.0, 5.0), Vec2(15.0, 5.0), Vec2(25.0, 5.0)};
  const BalanceCosts costs;
  WorkArea area(grid, 0, 3);
  area.partition(sites, coverage, &costs);
  ASSERT_NEAR(area.remaining(1), 100, 2);
  int covered = 0;
  for (CellIndex c = 0; c < static_cast<CellIndex>(grid.cell_count()); ++c) {
    if (area.owner()[c] == 0 && grid.col_of(c) < 8) {
      coverage.add_visit(0, c);
      area.note_covered(c);
      ++covered;
    }
  }
  const int left0 = area.remaining(0), left2 = area.remaining(2), middle = area.remaining(1);
  const std::vector<std::optional<Vec2>> positions{Vec2(8.5, 5.0), std::nullopt, Vec2(25.0, 5.0)};
  area.hand_over(1, {false, true, false}, positions, coverage, false);
  EXPECT_EQ(area.remaining(1), 0);
  // At once by the nearest start, as every agent does at that step...
  EXPECT_EQ(area.remaining(0), left0 + 50);
  EXPECT_EQ(area.remaining(2), left2 + 50);
  // ... and balanced at the next exchange, when the replicas and positions agree.
  area.rebalance(positions, HelpCosts{}, {false, true, false}, coverage, false);
  EXPECT_EQ(area.remaining(0) + area.remaining(2), left0 + left2 + middle);
  // At 1 cell per step robot 0 holds 20 steps of work, robot 2 100. Robot 0 taking k
  // cells of the middle, 2 m away (x = 10.5), ends at 20 + 2 + k; robot 2, 5.5 m away
  // (x = 19.5), at 100 + 5.5 + (100 - k): even for k = 91.75.
  EXPECT_EQ(covered, 80);
  EXPECT_EQ(left0, 20);
  EXPECT_EQ(left2, 100);
  const int took0 = area.remaining(0) - left0, took2 = area.remaining(2) - left2;
  EXPECT_NEAR(took0, 91.75, 3.0) << "robot 2 took " << took2;
  EXPECT_EQ(area.own_uncovered(), area.remaining(0));
}

TEST(WorkArea, AHelperTakesTheCellsNearestItOfTheCellItJoins) {
  const Grid grid(FieldSpec{10.0, 4.0}, 1.0);
  CoverageReplica coverage(2, grid.cell_count());
  // Robot 1's own cell (the east half) is all covered: it helps robot 0.
  WorkArea helper(grid, 1, 2);
  helper.partition({Vec2(2.5, 2.0), Vec2(7.5, 2.0)}, coverage);
  for (int col = 5; col < 10; ++col) {
    for (int row = 0; row < 4; ++row) {
      coverage.add_visit(1, grid.index(col, row));
      helper.note_covered(grid.index(col, row));
    }
  }
  EXPECT_EQ(helper.own_uncovered(), 0);
  const std::vector<std::optional<Vec2>> positions{Vec2(0.5, 2.0), Vec2(4.5, 2.0)};
  HelpCosts costs;
  costs.min_work_per_travel = 1.0;
  helper.rebalance(positions, costs, {false, false}, coverage, true);
  EXPECT_EQ(helper.works_in(), 0);
  // The cells of robot 0's half nearer robot 1 (at x = 4.5) than robot 0 (x = 0.5):
  // columns 3 and 4, 8 cells.
  const SearchArea search = helper.search_area(true, false);
  EXPECT_EQ(search.own_uncovered, 8);
  EXPECT_EQ((*search.own_cell)[grid.index(4, 0)], 1);
  EXPECT_EQ((*search.own_cell)[grid.index(2, 0)], 0);
  EXPECT_FALSE(search.elsewhere_when_done);
}

}  // namespace
}  // namespace swarm
