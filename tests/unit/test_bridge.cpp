// The robot bridge's pure parts: the differential-drive model of swarm_bridge_sim and the
// referee that computes ground truth from reported poses (swarm_observe).
#include <gtest/gtest.h>

#include <cmath>

#include "deploy/bridge/command_watchdog.hpp"
#include "deploy/bridge/diff_drive.hpp"
#include "deploy/bridge/peer_track.hpp"
#include "idl/proto/scenario_loader.hpp"
#include "world/core/referee.hpp"

namespace swarm {
namespace {

using bridge::DiffDriveLimits;
using bridge::integrate;
using bridge::turn_then_drive;

TEST(DiffDrive, StraightAheadBothWheelsAtTheSpeed) {
  const DiffDriveLimits limits{0.1, 2.0};
  const auto segments = turn_then_drive(Vec2(1.0, 0.0), 0.0, limits, 0.5);
  ASSERT_EQ(segments.size(), 1u);
  EXPECT_DOUBLE_EQ(segments[0].wheels.left, 1.0);
  EXPECT_DOUBLE_EQ(segments[0].wheels.right, 1.0);
  const Pose2 p = integrate(Pose2{Vec2(1.0, 1.0), 0.0}, segments, limits.wheel_base);
  EXPECT_NEAR(p.position.x(), 1.5, 1e-12);
  EXPECT_NEAR(p.position.y(), 1.0, 1e-12);
  EXPECT_TRUE(turn_then_drive(Vec2(0.0, 0.0), 1.0, limits, 0.5).empty());
}

TEST(DiffDrive, TurnsInPlaceThenDrivesAlongTheCommandNeverOffIt) {
  // Wheels 2 m/s, 0.1 m apart: it turns at 40 rad/s, a quarter turn in pi / 80 s.
  const DiffDriveLimits limits{0.1, 2.0};
  const auto segments = turn_then_drive(Vec2(0.0, 1.0), 0.0, limits, 0.5);
  ASSERT_EQ(segments.size(), 2u);
  EXPECT_NEAR(segments[0].dt, M_PI / 80.0, 1e-12);
  EXPECT_NEAR(segments[0].wheels.left + segments[0].wheels.right, 0.0, 1e-12);  // in place
  EXPECT_GT(segments[0].wheels.right, segments[0].wheels.left);                  // counter-clockwise
  const Pose2 p = integrate(Pose2{Vec2(0.0, 0.0), 0.0}, segments, limits.wheel_base);
  EXPECT_NEAR(p.position.x(), 0.0, 1e-12);
  EXPECT_NEAR(p.position.y(), 0.5 - M_PI / 80.0, 1e-12);
  EXPECT_NEAR(p.heading, M_PI / 2.0, 1e-12);
  // Whatever the heading and command, the displacement is v dt times a factor in [0, 1].
  for (int k = 0; k < 64; ++k) {
    const double theta = -M_PI + 0.1 * k;
    const Vec2 v(std::cos(0.7 * k) * (1.0 + 0.05 * k), std::sin(1.3 * k));
    const Pose2 q = integrate(Pose2{Vec2(0.0, 0.0), theta}, turn_then_drive(v, theta, limits, 0.2), limits.wheel_base);
    const double along = q.position.dot(v) / v.squaredNorm() / 0.2;
    EXPECT_NEAR((q.position - along * 0.2 * v).norm(), 0.0, 1e-9) << k;
    EXPECT_GE(along, -1e-12) << k;
    EXPECT_LE(along, 1.0 + 1e-12) << k;
  }
}

TEST(DiffDrive, WheelLimitCapsTheSpeedAndALongTurnTakesThePeriod) {
  const DiffDriveLimits limits{0.2, 1.0};
  const auto fast = turn_then_drive(Vec2(3.0, 0.0), 0.0, limits, 1.0);
  ASSERT_EQ(fast.size(), 1u);
  EXPECT_DOUBLE_EQ(fast[0].wheels.left, 1.0);
  // Turning at 10 rad/s, half a turn takes 0.314 s: a period of 0.1 s goes on turning.
  const auto turn = turn_then_drive(Vec2(-1.0, 1e-3), 0.0, limits, 0.1);
  ASSERT_EQ(turn.size(), 1u);
  const Pose2 p = integrate(Pose2{Vec2(2.0, 2.0), 0.0}, turn, limits.wheel_base);
  EXPECT_NEAR((p.position - Vec2(2.0, 2.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(p.heading, 1.0, 1e-12);
  // A quarter circle of radius 1: wheels 0.9 and 1.1 m/s, 0.2 m apart, omega 1 rad/s.
  const Pose2 arc = integrate(Pose2{Vec2(0.0, 0.0), 0.0}, {0.9, 1.1}, 0.2, M_PI / 2.0);
  EXPECT_NEAR(arc.position.x(), 1.0, 1e-12);
  EXPECT_NEAR(arc.position.y(), 1.0, 1e-12);
  EXPECT_NEAR(arc.heading, M_PI / 2.0, 1e-12);
}

MissionConfig field_of(double w, double h, int robots) {
  MissionConfig m = default_scenario();
  m.field = FieldSpec{w, h};
  m.robots.count = robots;
  m.targets.clear();
  m.obstacles.clear();
  return m;
}

TEST(CommandWatchdog, AppliesACommandForAtMostItsPeriodsAndNeverWhenStale) {
  using bridge::CommandWatchdog;
  using std::chrono::milliseconds;
  const auto t0 = CommandWatchdog::Clock::time_point{} + std::chrono::hours(1);
  CommandWatchdog watchdog(milliseconds(150), 3);  // 20 Hz, H = 3
  EXPECT_EQ(watchdog.apply(t0).hold, CommandWatchdog::Hold::kNoCommand);
  ASSERT_TRUE(watchdog.take(Vec2(0.1, 0.0), 7, t0));
  // Boundaries bunched after a late one (10 ms apart): H applications, then it holds
  // although the command is only 30 ms old.
  for (int i = 0; i < 3; ++i) {
    const auto d = watchdog.apply(t0 + milliseconds(10 * i));
    EXPECT_EQ(d.hold, CommandWatchdog::Hold::kNone);
    EXPECT_EQ(d.velocity, Vec2(0.1, 0.0));
    EXPECT_EQ(d.step, 7u);
  }
  const auto fourth = watchdog.apply(t0 + milliseconds(30));
  EXPECT_EQ(fourth.hold, CommandWatchdog::Hold::kPeriodsUsed);
  EXPECT_EQ(fourth.velocity, Vec2(0.0, 0.0));
  EXPECT_EQ(fourth.step, 0u);
  // A late or repeated command gets no more periods; a newer one gets its own H.
  EXPECT_FALSE(watchdog.take(Vec2(0.2, 0.0), 6, t0 + milliseconds(31)));
  EXPECT_FALSE(watchdog.take(Vec2(0.2, 0.0), 7, t0 + milliseconds(31)));
  EXPECT_EQ(watchdog.apply(t0 + milliseconds(40)).hold, CommandWatchdog::Hold::kPeriodsUsed);
  ASSERT_TRUE(watchdog.take(Vec2(0.0, 0.3), 8, t0 + milliseconds(50)));
  EXPECT_EQ(watchdog.apply(t0 + milliseconds(50)).velocity, Vec2(0.0, 0.3));
  // Older than 150 ms: stale, whatever periods it has left.
  const auto stale = watchdog.apply(t0 + milliseconds(201));
  EXPECT_EQ(stale.hold, CommandWatchdog::Hold::kStale);
  EXPECT_NEAR(stale.age_s, 0.151, 1e-9);
  EXPECT_EQ(stale.velocity, Vec2(0.0, 0.0));
}

TEST(PeerTrack, MovesOnAtItsVelocityUpToTheHorizonThenStandsAtItsLastPose) {
  bridge::PeerTrack track;
  EXPECT_TRUE(track.take(Pose2{Vec2(1.0, 1.0), 0.0}, 100.0));
  EXPECT_EQ(track.velocity, Vec2(0.0, 0.0));  // one pose: no velocity
  EXPECT_TRUE(track.take(Pose2{Vec2(1.5, 1.0), 0.0}, 100.05));
  EXPECT_NEAR(track.velocity.x(), 10.0, 1e-9);
  EXPECT_FALSE(track.take(Pose2{Vec2(9.0, 9.0), 0.0}, 100.05));  // not newer: ignored
  EXPECT_NEAR(track.pose.position.x(), 1.5, 1e-12);
  const double horizon = 0.1;
  // Its next report is on its way: moved on (or back) at 10 m/s.
  EXPECT_NEAR(track.position_at(100.10, horizon).x(), 2.0, 1e-9);
  EXPECT_NEAR(track.position_at(100.14, horizon).x(), 2.4, 1e-9);
  EXPECT_NEAR(track.position_at(100.00, horizon).x(), 1.0, 1e-9);
  EXPECT_NEAR(track.position_at(99.00, horizon).x(), 0.5, 1e-9);  // back at most the horizon
  // Its reports stopped (its bridge was killed): it stands where it last reported, not
  // a horizon's motion further on.
  EXPECT_EQ(track.position_at(100.16, horizon), Vec2(1.5, 1.0));
  EXPECT_EQ(track.position_at(200.0, horizon), Vec2(1.5, 1.0));
  // After a silence of a second or more, the next pose gives no velocity.
  EXPECT_TRUE(track.take(Pose2{Vec2(3.0, 1.0), 0.0}, 101.5));
  EXPECT_EQ(track.velocity, Vec2(0.0, 0.0));
}

TEST(Referee, SweepsThroughEveryReportedPoseAndCountsContactsOnce) {
  const MissionConfig m = field_of(4.0, 1.0, 2);
  Referee r(m);
  // Robot 0 drives along y = 0.5 in three reports within one period; robot 1 is not heard of yet.
  r.observe(0, {{{0.0, Vec2(0.2, 0.5)}}, {}}, 0.0);
  r.observe(1, {{{0.1, Vec2(1.5, 0.5)}, {0.2, Vec2(2.5, 0.5)}, {0.3, Vec2(3.8, 0.5)}}, {}}, 0.3);
  EXPECT_TRUE(r.coverage().full());
  EXPECT_EQ(*r.coverage().steps_to_full_coverage(), 1u);
  EXPECT_TRUE(r.done());
  // Two robots swapping places within a period meet once.
  Referee c(field_of(4.0, 4.0, 2));
  c.observe(0, {{{0.0, Vec2(1.0, 2.0)}}, {{0.0, Vec2(3.0, 2.0)}}}, 0.0);
  const auto met = c.observe(1, {{{1.0, Vec2(3.0, 2.0)}}, {{1.0, Vec2(1.0, 2.0)}}}, 1.0);
  ASSERT_EQ(met.size(), 1u);
  EXPECT_NEAR(met[0].t_s, 0.5, 1e-12);
  EXPECT_NEAR(met[0].distance, 0.0, 1e-12);
  EXPECT_TRUE(c.observe(2, {{}, {}}, 2.0).empty());
  EXPECT_EQ(c.summary().robot_collisions, 1);
  EXPECT_EQ(c.summary().silent_robot_steps, 2);
  EXPECT_THROW(c.observe(2, {{}, {}}, 2.0), std::invalid_argument);
  EXPECT_THROW(c.observe(3, {{}}, 3.0), std::invalid_argument);
}

TEST(ContactWatch, RobotsOnClocksOutOfPhaseTouchOnlyWhenTheyMeet) {
  // Robot 0 crosses x = 2 at t = 1 s going east; robot 1 crosses the same point at t = 1.5 s
  // going north, 0.5 m per 0.5 s: they are never closer than 0.35 m. Compared period by
  // period (robot 0's report of t = 1.2 beside robot 1's of t = 1.7) they would seem to meet.
  ContactWatch w(2, 0.1);
  for (int k = 0; k <= 10; ++k) {
    const double t0 = 0.2 * k, t1 = 0.2 * k + 0.5;
    w.report(0, {t0, Vec2(2.0 + (t0 - 1.0), 2.0)});
    w.report(1, {t1, Vec2(2.0, 2.0 + (t1 - 1.5))});
  }
  EXPECT_TRUE(w.advance(1.0).empty());
  EXPECT_TRUE(w.advance(2.5).empty());
  EXPECT_EQ(w.contacts(), 0);
  // Closest approach of the two (relative velocity (1, -1) m/s): at t = 1.25 s, 0.5/sqrt(2) m.
  ContactWatch near(2, 0.36);
  for (int k = 0; k <= 10; ++k) {
    const double t0 = 0.2 * k, t1 = 0.2 * k + 0.5;
    near.report(0, {t0, Vec2(2.0 + (t0 - 1.0), 2.0)});
    near.report(1, {t1, Vec2(2.0, 2.0 + (t1 - 1.5))});
  }
  const auto met = near.advance(2.5);
  ASSERT_EQ(met.size(), 1u);
  EXPECT_NEAR(met[0].t_s, 1.25, 1e-9);
  EXPECT_NEAR(met[0].distance, 0.5 / std::sqrt(2.0), 1e-9);
}

TEST(ContactWatch, AStandingRobotIsWhereItLastReportedAndAContactCountsOncePerMeeting) {
  ContactWatch w(2, 0.1, 0.5);
  w.report(0, {0.0, Vec2(0.0, 0.0)});  // then silent: it stands there (a dead robot)
  w.report(1, {0.0, Vec2(1.0, 0.0)});
  w.report(1, {1.0, Vec2(0.05, 0.0)});
  EXPECT_EQ(w.advance(1.0).size(), 1u);
  w.report(1, {2.0, Vec2(0.0, 0.05)});  // still touching: the same contact
  EXPECT_TRUE(w.advance(2.0).empty());
  w.report(1, {3.0, Vec2(1.0, 0.0)});  // leaves within this check
  EXPECT_TRUE(w.advance(3.0).empty());
  w.report(1, {4.0, Vec2(2.0, 0.0)});
  EXPECT_TRUE(w.advance(4.0).empty());  // apart for a whole check
  w.report(1, {5.0, Vec2(0.0, 0.0)});
  EXPECT_EQ(w.advance(5.0).size(), 1u);  // a second meeting
  EXPECT_EQ(w.contacts(), 2);
  // Before its first report a robot is nowhere; reports out of order are ignored.
  ContactWatch late(2, 0.1, 0.5);
  late.report(0, {0.0, Vec2(0.0, 0.0)});
  late.report(1, {2.0, Vec2(3.0, 0.0)});
  late.report(1, {1.0, Vec2(0.0, 0.0)});
  EXPECT_TRUE(late.advance(2.0).empty());
  EXPECT_THROW(late.report(2, {3.0, Vec2(0.0, 0.0)}), std::invalid_argument);
  EXPECT_THROW(ContactWatch(2, 0.0), std::invalid_argument);
  EXPECT_THROW(ContactWatch(2, 0.1, 0.0), std::invalid_argument);
}

TEST(ContactWatch, AReportStillOnItsWayIsNoRobotStandingStill) {
  // Robot 0 leaves P = (1, 1) at t = 0 for (3, 1) at t = 1; its report of t = 1 comes only
  // after a check up to t = 1. Robot 1 reaches P at t = 0.8. Had robot 0 been taken to
  // stand at P until its report came, they would have touched.
  ContactWatch w(2, 0.1);
  w.report(0, {0.0, Vec2(1.0, 1.0)});
  w.report(1, {0.0, Vec2(1.0, 3.0)});
  w.report(1, {0.8, Vec2(1.0, 1.0)});
  w.report(1, {1.0, Vec2(1.0, 1.5)});
  EXPECT_TRUE(w.advance(1.0).empty());  // robot 0 is known up to t = 0 only
  w.report(0, {1.0, Vec2(3.0, 1.0)});
  EXPECT_TRUE(w.advance(1.0).empty());
  EXPECT_EQ(w.contacts(), 0);
  EXPECT_GT(w.closest().distance, 0.5);
}

TEST(Referee, RefusesMissionsItCannotReferee) {
  MissionConfig m = field_of(4.0, 4.0, 2);
  m.targets.push_back(TargetSpec{});
  EXPECT_THROW(Referee{m}, std::invalid_argument);
}

}  // namespace
}  // namespace swarm
