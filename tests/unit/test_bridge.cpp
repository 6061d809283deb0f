// The robot bridge's pure parts: the differential-drive model of swarm_bridge_sim and the
// referee that computes ground truth from reported poses (swarm_observe).
#include <gtest/gtest.h>

#include <cmath>

#include "deploy/bridge/diff_drive.hpp"
#include "idl/proto/scenario_loader.hpp"
#include "world/core/referee.hpp"

namespace swarm {
namespace {

using bridge::DiffDriveLimits;
using bridge::integrate;
using bridge::wheel_speeds_for;

TEST(DiffDrive, StraightAheadBothWheelsAtTheSpeed) {
  const DiffDriveLimits limits{0.1, 2.0, 10.0};
  const auto w = wheel_speeds_for(Vec2(1.0, 0.0), 0.0, limits);
  EXPECT_DOUBLE_EQ(w.left, 1.0);
  EXPECT_DOUBLE_EQ(w.right, 1.0);
  const Pose2 p = integrate(Pose2{Vec2(1.0, 1.0), 0.0}, w, limits.wheel_base, 0.5);
  EXPECT_NEAR(p.position.x(), 1.5, 1e-12);
  EXPECT_NEAR(p.position.y(), 1.0, 1e-12);
}

TEST(DiffDrive, ACommandBehindTurnsInPlaceAndNeverBacksUp) {
  const DiffDriveLimits limits{0.1, 2.0, 10.0};
  const auto w = wheel_speeds_for(Vec2(-1.0, 0.1), 0.0, limits);
  EXPECT_NEAR(w.left + w.right, 0.0, 1e-12);  // no forward motion
  EXPECT_GT(w.right, w.left);                  // turns left, toward +y
  EXPECT_LE(std::max(std::abs(w.left), std::abs(w.right)), limits.max_wheel_speed + 1e-12);
  EXPECT_EQ(wheel_speeds_for(Vec2(0.0, 0.0), 1.0, limits).left, 0.0);
}

TEST(DiffDrive, WheelLimitScalesBothWheelsAndTheArcIsExact) {
  const DiffDriveLimits limits{0.2, 1.0, 10.0};
  const auto w = wheel_speeds_for(Vec2(3.0, 3.0), 0.0, limits);
  EXPECT_NEAR(std::max(std::abs(w.left), std::abs(w.right)), 1.0, 1e-12);
  // A quarter circle of radius 1: wheels 0.9 and 1.1 m/s, 0.2 m apart, omega 1 rad/s.
  const Pose2 p = integrate(Pose2{Vec2(0.0, 0.0), 0.0}, {0.9, 1.1}, 0.2, M_PI / 2.0);
  EXPECT_NEAR(p.position.x(), 1.0, 1e-12);
  EXPECT_NEAR(p.position.y(), 1.0, 1e-12);
  EXPECT_NEAR(p.heading, M_PI / 2.0, 1e-12);
}

MissionConfig field_of(double w, double h, int robots) {
  MissionConfig m = default_scenario();
  m.field = FieldSpec{w, h};
  m.robots.count = robots;
  m.targets.clear();
  m.obstacles.clear();
  return m;
}

TEST(Referee, SweepsThroughEveryReportedPoseAndCountsContactsOnce) {
  const MissionConfig m = field_of(4.0, 1.0, 2);
  Referee r(m);
  // Robot 0 drives along y = 0.5 in three reports within one period; robot 1 is not heard of yet.
  r.observe(0, {{Vec2(0.2, 0.5)}, {}});
  r.observe(1, {{Vec2(1.5, 0.5), Vec2(2.5, 0.5), Vec2(3.8, 0.5)}, {}});
  EXPECT_TRUE(r.coverage().full());
  EXPECT_EQ(*r.coverage().steps_to_full_coverage(), 1u);
  EXPECT_TRUE(r.done());
  // Two robots swapping places within a period meet once.
  Referee c(field_of(4.0, 4.0, 2));
  c.observe(0, {{Vec2(1.0, 2.0)}, {Vec2(3.0, 2.0)}});
  c.observe(1, {{Vec2(3.0, 2.0)}, {Vec2(1.0, 2.0)}});
  c.observe(2, {{}, {}});
  EXPECT_EQ(c.summary().robot_collisions, 1);
  EXPECT_EQ(c.summary().silent_robot_steps, 2);
  EXPECT_THROW(c.observe(2, {{}, {}}), std::invalid_argument);
  EXPECT_THROW(c.observe(3, {{}}), std::invalid_argument);
}

TEST(Referee, RefusesMissionsItCannotReferee) {
  MissionConfig m = field_of(4.0, 4.0, 2);
  m.targets.push_back(TargetSpec{});
  EXPECT_THROW(Referee{m}, std::invalid_argument);
}

}  // namespace
}  // namespace swarm
