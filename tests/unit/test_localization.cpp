// localization { mode: RELATIVE } (docs/localization.md): the world's sensing without a
// global frame, the agents' estimates, whole runs in process, and the wire.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "agent/core/agent_core.hpp"
#include "agent/core/localization.hpp"
#include "common/angles.hpp"
#include "deploy/inproc_driver.hpp"
#include "idl/dds/convert.hpp"
#include "idl/proto/scenario_loader.hpp"
#include "world/core/relative_sensing.hpp"
#include "world/core/world_sim.hpp"

namespace swarm {
namespace {

MissionConfig relative(int robots, std::uint64_t seed, double range = 0.0) {
  MissionConfig m = default_scenario();
  m.field = FieldSpec{15.0, 12.0};
  m.robots.count = robots;
  m.seed = seed;
  m.termination.max_steps = 5000;
  m.localization.mode = LocalizationSpec::Mode::kRelative;
  m.localization.range = range;
  return m;
}

MissionConfig noisy(MissionConfig m) {
  m.noise = NoiseSpec{0.005, 0.002, 0.02, 0.01};
  return m;
}

TEST(RelativeSensing, TheRobotReadsItsOwnFrameAndNotTheMissions) {
  const MissionConfig m = relative(4, 3);
  const WorldSim world(m);
  bool some_turned = false;
  for (RobotId i = 0; i < 4; ++i) {
    const SensingFrame f = world.sense(i);
    EXPECT_EQ(f.odometry.position, Vec2(0.0, 0.0));
    EXPECT_EQ(f.odometry.heading, 0.0);
    EXPECT_EQ(f.ranged_robots.size(), 3u);  // the field's diagonal: everyone in reach
    EXPECT_EQ(f.markers.size(), 4u);        // the field's corners
    some_turned = some_turned || std::abs(world.robots()[i].pose.heading) > 0.1;
    // The bearing of a corner is in the robot's frame: its true heading is in it.
    const Vec2 d = m.markers()[static_cast<std::size_t>(f.markers[0].id)] - world.robots()[i].pose.position;
    EXPECT_NEAR(wrap_angle(std::atan2(d.y(), d.x()) - world.robots()[i].pose.heading - f.markers[0].bearing), 0.0,
                1e-12);
  }
  EXPECT_TRUE(some_turned) << "every start heading 0: the robots would share the mission's axes";
}

TEST(RelativeSensing, OdometryDriftsOnlyWhileTheRobotMovesAndCommandsAreInItsFrame) {
  MissionConfig m = noisy(relative(1, 1));
  RelativeSensing sensing(m, 1);
  const double h0 = sensing.start_heading(0);
  Pose2 truth{Vec2(5.0, 5.0), h0};
  // A command along the odometry frame's x axis drives along the start heading.
  const Vec2 v = sensing.to_mission(0, Vec2(0.3, 0.0), truth);
  EXPECT_NEAR(v.x(), 0.3 * std::cos(h0), 1e-12);
  EXPECT_NEAR(v.y(), 0.3 * std::sin(h0), 1e-12);
  Step k = 0;
  for (; k < 200; ++k) {
    const Pose2 before = truth;
    truth.position += sensing.to_mission(0, Vec2(0.05, 0.0), truth);
    sensing.moved(0, k, before, truth);
  }
  const Pose2 driven = sensing.odometry(0);
  EXPECT_GT(driven.position.norm(), 9.0);
  EXPECT_GT(std::abs(driven.position.norm() - 10.0) + std::abs(driven.position.y()), 1e-3) << "no drift at all";
  sensing.moved(0, k, truth, truth);  // standing still: no slip
  EXPECT_EQ(sensing.odometry(0).position, driven.position);
  EXPECT_EQ(sensing.odometry(0).heading, driven.heading);
}

SensingFrame marker_readings(const std::vector<Vec2>& markers, const Pose2& truth, const Pose2& odometry) {
  SensingFrame f;
  f.odometry = odometry;
  for (std::size_t m = 0; m < markers.size(); ++m) {
    const Vec2 d = markers[m] - truth.position;
    f.markers.push_back(
        RangeBearing{static_cast<int>(m), d.norm(), wrap_angle(std::atan2(d.y(), d.x()) - truth.heading)});
  }
  return f;
}

TEST(RelativeLocalization, OneRangeReadingMovesThePositionByTheKalmanGain) {
  // Prior sigma 0.01 m per axis (the ranging's), the reading's 0.01 m: the gain is 1/2.
  RelativeLocalization loc({Vec2(10.0, 0.0)}, NoiseSpec{0.0, 0.0, 0.01, 0.01});
  loc.set_start(Pose2{Vec2(0.0, 0.0), 0.0}, Pose2{});
  SensingFrame f;
  f.markers.push_back(RangeBearing{0, 10.05, 0.0});  // 5 cm farther than the estimate says
  const Pose2 p = loc.own_pose(f);
  EXPECT_NEAR(p.position.x(), -0.025, 1e-12);
  EXPECT_NEAR(p.position.y(), 0.0, 1e-12);  // the bearing agrees: y and heading stay
  EXPECT_NEAR(p.heading, 0.0, 1e-12);
  // x's variance halves; y's shrinks by the bearing's row (0, -1/10, -1) of the Jacobian:
  // 1e-4 - (1e-4 / 10)^2 / (1e-4 / 100 + 1e-4 + 1e-4), the larger.
  EXPECT_NEAR(loc.position_sigma(), std::sqrt(1e-4 - 1e-10 / (1e-6 + 2e-4)), 1e-12);
}

TEST(RelativeLocalization, MarkersInViewPullADriftedEstimateBack) {
  const std::vector<Vec2> markers{Vec2(0.0, 0.0), Vec2(30.0, 0.0), Vec2(30.0, 30.0)};
  RelativeLocalization loc(markers, NoiseSpec{0.02, 0.002, 0.01, 0.01});
  // The odometry frame is believed 0.5 m and 3 degrees off where it is; the odometry itself is exact.
  const Pose2 truth_start{Vec2(4.0, 3.0), 0.4};
  loc.set_start(Pose2{Vec2(4.5, 3.2), 0.4 + 0.05}, Pose2{});
  // 200 steps of 0.1 m without a marker in view: the error stays, the sigma grows to cover it.
  Pose2 odometry;
  for (int step = 0; step < 200; ++step) {
    odometry.position.x() += 0.1;
    SensingFrame f;
    f.odometry = odometry;
    loc.own_pose(f);
  }
  const Pose2 truth = compose(truth_start, odometry);
  SensingFrame still;
  still.odometry = odometry;
  Pose2 estimate = loc.own_pose(still);
  const double drifted = (estimate.position - truth.position).norm();
  EXPECT_GT(drifted, 0.5);
  EXPECT_LT(drifted, 3.0 * loc.position_sigma());
  // Three markers in view for 10 steps, the robot standing.
  for (int step = 0; step < 10; ++step) estimate = loc.own_pose(marker_readings(markers, truth, odometry));
  EXPECT_LT((estimate.position - truth.position).norm(), 0.01);
  EXPECT_LT(std::abs(wrap_angle(estimate.heading - truth.heading)), 1e-3);
  EXPECT_LT(loc.position_sigma(), 0.02);
  // Its commands go out in odometry axes: the swarm frame's x axis rotated by -heading.
  const Vec2 v = loc.to_robot_axes(Vec2(1.0, 0.0));
  EXPECT_NEAR(std::atan2(v.y(), v.x()), -truth.heading, 1e-3);
}

TEST(RelativeLocalization, APeerInViewCorrectsWithItsOwnSigma) {
  // The same reading of a peer moves the estimate less the less sure the peer is.
  auto corrected_x = [](double peer_sigma) {
    RelativeLocalization loc({}, NoiseSpec{0.0, 0.0, 0.01, 0.01});
    loc.set_start(Pose2{Vec2(0.0, 0.0), 0.0}, Pose2{});
    loc.own_pose(SensingFrame{});
    return loc.correct({PeerSighting{Vec2(10.0, 0.0), peer_sigma, RangeBearing{1, 10.05, 0.0}}}).position.x();
  };
  EXPECT_NEAR(corrected_x(0.0), -0.025, 1e-12);
  // Gain 1e-4 / (1e-4 + 1e-4 + 0.02^2) = 1/6.
  EXPECT_NEAR(corrected_x(0.02), -0.05 / 6.0, 1e-12);
}

TEST(InprocRelative, WithoutNoiseTheAgentsKnowTheirPosesExactly) {
  const RunSummary s = run_inproc(relative(5, 2, 10.0));
  EXPECT_TRUE(s.full_coverage);
  ASSERT_TRUE(s.pose_error);
  EXPECT_LT(s.pose_error->start_max_m, 1e-6);
  EXPECT_LT(s.pose_error->run_max_m, 1e-6);
  EXPECT_LT(s.pose_error->start_heading_max_deg, 1e-4);
  EXPECT_EQ(s.pose_error->samples, s.steps * 5);
  EXPECT_EQ(s.collisions, 0);
}

TEST(InprocRelative, WithNoiseTheRunIsAPureFunctionOfScenarioAndSeed) {
  const RunSummary a = run_inproc(noisy(relative(5, 4, 8.0)));
  const RunSummary b = run_inproc(noisy(relative(5, 4, 8.0)));
  auto without_time = [](RunSummary s) {
    s.wall_s = s.steps_per_s = 0.0;
    return to_json(s);
  };
  EXPECT_EQ(without_time(a), without_time(b));
  ASSERT_TRUE(a.pose_error);
  EXPECT_GT(a.pose_error->run_p50_m, 0.0);  // the noise is there
  // Errors of centimetres: the frame from 5 surveys, markers in view at 8 m.
  EXPECT_LT(a.pose_error->start_max_m, 0.1);
  EXPECT_LT(a.pose_error->run_p95_m, 0.1);
  EXPECT_TRUE(a.full_coverage);
}

TEST(InprocRelative, AnUnconnectedRangeGraphStopsTheRunAtTheStart) {
  EXPECT_THROW(run_inproc(relative(5, 2, 1.0)), FrameError);
}

TEST(RelativeWire, SurveysEstimatesAndRangingCrossTheWireAndBadOnesAreRejected) {
  MissionConfig m = relative(3, 1, 5.0);
  const dds::SampleLimits limits = dds::limits_of(m, 100);
  PeerState p{1, 0, Pose2{}, AgentMode::kSearching};
  p.survey_robots = {RangeBearing{0, 2.0, 0.5}};
  p.survey_markers = {RangeBearing{3, 4.0, -1.0}};
  const auto back = dds::from_sample(dds::to_sample(p), limits);
  ASSERT_TRUE(back.value) << back.error;
  EXPECT_EQ(back.value->survey_markers.at(0).id, 3);
  EXPECT_EQ(back.value->survey_robots.at(0).range, 2.0);
  p.survey_markers = {RangeBearing{4, 4.0, 0.0}};
  EXPECT_EQ(dds::from_sample(dds::to_sample(p), limits).error, "survey_markers: marker 4 of 4");
  p.survey_markers = {RangeBearing{0, 5.5, 0.0}};
  EXPECT_NE(dds::from_sample(dds::to_sample(p), limits).error.find("beyond the ranging range"), std::string::npos);
  p.survey_markers.clear();
  p.survey_robots = {RangeBearing{1, 1.0, 0.0}};
  EXPECT_EQ(dds::from_sample(dds::to_sample(p), limits).error, "survey_robots: the sensing robot itself");
  VelocityCommand c;
  c.has_estimate = true;
  c.estimate = Pose2{Vec2(1.0, 2.0), 0.3};
  const auto cmd = dds::from_sample(dds::to_sample(2, 7, c), limits);
  ASSERT_TRUE(cmd.value) << cmd.error;
  EXPECT_TRUE(cmd.value->second.has_estimate);
  EXPECT_EQ(cmd.value->second.estimate.position, Vec2(1.0, 2.0));
  c.estimate.heading = std::nan("");
  EXPECT_EQ(dds::from_sample(dds::to_sample(2, 7, c), limits).error, "non-finite pose estimate");
  // In MISSION mode a frame carries no ranging.
  m.localization.mode = LocalizationSpec::Mode::kMission;
  SensingFrame f;
  f.robot = 0;
  f.markers = {RangeBearing{0, 1.0, 0.0}};
  EXPECT_EQ(dds::from_sample(dds::to_sample(f, {0}), dds::limits_of(m, 100)).error, "markers: marker 0 of 0");
}

TEST(RelativeScenario, TheLocalizationBlockIsCheckedWhereItIsSet) {
  auto error_of = [](const std::string& text) {
    try {
      parse_scenario_with(text, "bad.pbtxt", {});
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of("localization { mode: RELATIVE }\nclock { mode: WALL }").find("lockstep only"), std::string::npos);
  EXPECT_NE(error_of("localization { marker { x: 1 y: 1 } }").find("one marker fixes no heading"), std::string::npos);
  EXPECT_NE(error_of("field { width: 10 height: 10 }\nlocalization { marker { x: 1 y: 1 } marker { x: 11 y: 1 } }")
                .find("localization.marker[1].x"),
            std::string::npos);
  EXPECT_NE(error_of("robots { count: 3 }\nlocalization { mode: RELATIVE }\nfailure { robot: 1 step: 5 kind: BLIND }")
                .find("do not go with localization"),
            std::string::npos);
  EXPECT_NE(error_of("noise { range_sigma: 0.1 }").find("RELATIVE } only"), std::string::npos);
  EXPECT_EQ(error_of("localization { mode: RELATIVE }\nnoise { range_sigma: 0.1 }"), "");
}

}  // namespace
}  // namespace swarm
