// The swarm's frame (agent/core/swarm_frame.hpp) against the truth it was measured from.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "agent/core/swarm_frame.hpp"
#include "common/angles.hpp"

namespace swarm {
namespace {

const std::vector<Vec2> kCorners{Vec2(0.0, 0.0), Vec2(20.0, 0.0), Vec2(20.0, 20.0), Vec2(0.0, 20.0)};

RangeBearing reading(const Pose2& from, const Vec2& at, int id, double range_sigma, double bearing_sigma,
                     std::mt19937_64& rng) {
  std::normal_distribution<double> unit(0.0, 1.0);
  const Vec2 d = at - from.position;
  return RangeBearing{id, d.norm() + range_sigma * unit(rng),
                      wrap_angle(std::atan2(d.y(), d.x()) - from.heading + bearing_sigma * unit(rng))};
}

/// What each robot measures within `range` (m) of the others and of the markers.
std::vector<FrameSurvey> survey(const std::vector<Pose2>& truth, const std::vector<Vec2>& markers, double range,
                                double range_sigma, double bearing_sigma, std::mt19937_64& rng) {
  std::vector<FrameSurvey> out;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    FrameSurvey s;
    s.robot = static_cast<RobotId>(i);
    for (std::size_t j = 0; j < truth.size(); ++j) {
      if (j == i || (truth[j].position - truth[i].position).norm() > range) continue;
      s.robots.push_back(reading(truth[i], truth[j].position, static_cast<int>(j), range_sigma, bearing_sigma, rng));
    }
    for (std::size_t m = 0; m < markers.size(); ++m) {
      if ((markers[m] - truth[i].position).norm() > range) continue;
      s.markers.push_back(reading(truth[i], markers[m], static_cast<int>(m), range_sigma, bearing_sigma, rng));
    }
    out.push_back(s);
  }
  return out;
}

/// agree_frame throws a FrameError whose text holds `part`.
void expect_frame_error(const std::vector<FrameSurvey>& surveys, const std::vector<Vec2>& markers,
                        const std::string& part) {
  try {
    agree_frame(surveys, markers, FrameNoise{});
    ADD_FAILURE() << "no error, expected one with: " << part;
  } catch (const FrameError& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

std::vector<Pose2> random_starts(int n, double size, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> at(1.0, size - 1.0);
  std::uniform_real_distribution<double> heading(-std::numbers::pi, std::numbers::pi);
  std::vector<Pose2> out;
  for (int i = 0; i < n; ++i) out.push_back(Pose2{Vec2(at(rng), at(rng)), heading(rng)});
  return out;
}

TEST(SwarmFrame, WithoutNoiseEveryRobotLandsOnTheTruthUpToOneRigidTransform) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const auto truth = random_starts(12, 20.0, rng);
    // 14 m: not every robot sees every other or every corner.
    const auto surveys = survey(truth, kCorners, 14.0, 0.0, 0.0, rng);
    const AgreedFrame f = agree_frame(surveys, kCorners, FrameNoise{});
    ASSERT_EQ(f.field_poses.size(), truth.size());
    EXPECT_LT(f.rms_residual_m, 1e-9);
    EXPECT_EQ(f.swarm_poses[f.reference].position, Vec2(0.0, 0.0));
    for (std::size_t i = 0; i < truth.size(); ++i) {
      EXPECT_NEAR((f.field_poses[i].position - truth[i].position).norm(), 0.0, 1e-7)
          << "trial " << trial << " robot " << i;
      EXPECT_NEAR(wrap_angle(f.field_poses[i].heading - truth[i].heading), 0.0, 1e-7);
      // The swarm frame is the reference's start: one rigid transform carries it onto the field.
      const double c = std::cos(f.swarm_in_field.heading), s = std::sin(f.swarm_in_field.heading);
      const Vec2 p = f.swarm_poses[i].position;
      const Vec2 in_field = f.swarm_in_field.position + Vec2(c * p.x() - s * p.y(), s * p.x() + c * p.y());
      EXPECT_NEAR((in_field - truth[i].position).norm(), 0.0, 1e-7);
      EXPECT_NEAR(wrap_angle(f.swarm_poses[i].heading + f.swarm_in_field.heading - truth[i].heading), 0.0, 1e-7);
    }
    // The swarm frame is the reference's start pose.
    EXPECT_NEAR((f.swarm_in_field.position - truth[f.reference].position).norm(), 0.0, 1e-7);
    EXPECT_NEAR(wrap_angle(f.swarm_in_field.heading - truth[f.reference].heading), 0.0, 1e-7);
  }
}

TEST(SwarmFrame, WithNoiseTheErrorStaysWithinItsBoundOver30Seeds) {
  // 12 robots on a 20 x 20 field, ranging within 14 m, sigma 0.05 m and 0.02 rad: the
  // worst robot of each of 30 seeds within 0.15 m and 1.5 degrees of the truth.
  double worst_m = 0.0, worst_deg = 0.0;
  for (int seed = 1; seed <= 30; ++seed) {
    std::mt19937_64 rng(static_cast<unsigned>(seed));
    const auto truth = random_starts(12, 20.0, rng);
    const auto surveys = survey(truth, kCorners, 14.0, 0.05, 0.02, rng);
    const AgreedFrame f = agree_frame(surveys, kCorners, FrameNoise{0.05, 0.02});
    for (std::size_t i = 0; i < truth.size(); ++i) {
      worst_m = std::max(worst_m, (f.field_poses[i].position - truth[i].position).norm());
      worst_deg = std::max(
          worst_deg, std::abs(wrap_angle(f.field_poses[i].heading - truth[i].heading)) * 180.0 / std::numbers::pi);
    }
  }
  EXPECT_LT(worst_m, 0.15);
  EXPECT_LT(worst_deg, 1.5);
  std::printf("worst of 30 seeds: %.3f m, %.2f deg\n", worst_m, worst_deg);
}

TEST(SwarmFrame, ARobotThatSeesNeitherTheReferenceNorAMarkerIsPlacedThroughItsNeighbours) {
  // A line of robots 4 m apart, ranging within 5 m: only the first sees the two markers,
  // the last sees only the robot before it.
  std::vector<Pose2> truth;
  for (int i = 0; i < 6; ++i) truth.push_back(Pose2{Vec2(2.0 + 4.0 * i, 10.0), 0.3 * i});
  const std::vector<Vec2> markers{Vec2(0.0, 8.0), Vec2(0.0, 12.0)};
  std::mt19937_64 rng(1);
  const auto surveys = survey(truth, markers, 5.0, 0.0, 0.0, rng);
  ASSERT_TRUE(surveys[5].markers.empty());
  ASSERT_EQ(surveys[5].robots.size(), 1u);
  const AgreedFrame f = agree_frame(surveys, markers, FrameNoise{});
  EXPECT_NEAR((f.field_poses[5].position - truth[5].position).norm(), 0.0, 1e-7);
  EXPECT_NEAR(wrap_angle(f.field_poses[5].heading - truth[5].heading), 0.0, 1e-7);
  EXPECT_TRUE(f.reference == 0 || f.reference == 5) << "the ends of a line are its hull";
}

TEST(SwarmFrame, ARobotPlacedByTwoMarkersAloneJoinsTheFrame) {
  // Robot 1 stands apart from robot 0 but sees both markers, which robot 0 placed.
  const std::vector<Pose2> truth{Pose2{Vec2(2.0, 2.0), 0.5}, Pose2{Vec2(18.0, 2.0), -2.0}};
  const std::vector<Vec2> markers{Vec2(10.0, 0.0), Vec2(10.0, 4.0)};
  std::mt19937_64 rng(1);
  const auto surveys = survey(truth, markers, 9.0, 0.0, 0.0, rng);
  ASSERT_TRUE(surveys[1].robots.empty());
  const AgreedFrame f = agree_frame(surveys, markers, FrameNoise{});
  EXPECT_NEAR((f.field_poses[1].position - truth[1].position).norm(), 0.0, 1e-7);
  EXPECT_NEAR(wrap_angle(f.field_poses[1].heading - truth[1].heading), 0.0, 1e-7);
}

TEST(SwarmFrame, AnUnconnectedRangeGraphIsAnErrorNamingTheRobotsCutOff) {
  const std::vector<Pose2> truth{Pose2{Vec2(1.0, 1.0), 0.0}, Pose2{Vec2(2.0, 1.0), 0.0}, Pose2{Vec2(18.0, 18.0), 0.0},
                                 Pose2{Vec2(19.0, 18.0), 1.0}};
  std::mt19937_64 rng(1);
  expect_frame_error(survey(truth, kCorners, 3.0, 0.0, 0.0, rng), kCorners, "not connected: robots 2, 3");
}

TEST(SwarmFrame, FewerThanTwoMarkersSeenIsAnError) {
  const std::vector<Pose2> truth{Pose2{Vec2(1.0, 1.0), 0.0}, Pose2{Vec2(2.0, 1.0), 0.0}};
  std::mt19937_64 rng(1);
  expect_frame_error(survey(truth, kCorners, 3.0, 0.0, 0.0, rng), kCorners, "1 distinct marker(s) (0): at least two");
}

TEST(SwarmFrame, BadSurveysAreErrorsNamingTheRobot) {
  std::mt19937_64 rng(1);
  const auto truth = random_starts(3, 20.0, rng);
  auto surveys = survey(truth, kCorners, 30.0, 0.0, 0.0, rng);
  auto expect_error = [&](const std::vector<FrameSurvey>& s, const std::string& part) {
    expect_frame_error(s, kCorners, part);
  };
  auto s = surveys;
  s[1].robots[0].range = std::nan("");
  expect_error(s, "robot 1's survey has a bad reading of robot");
  s = surveys;
  s[2].markers[0].id = 9;
  expect_error(s, "robot 2's survey names marker 9 of 4");
  s = surveys;
  s[0].robots[0].id = 0;
  expect_error(s, "robot 0's survey names robot 0");
  s = surveys;
  s[2].robot = 1;
  expect_error(s, "two surveys of robot 1");
}

TEST(SwarmFrame, TheSurveysOrderChangesNoBit) {
  std::mt19937_64 rng(8);
  const auto truth = random_starts(10, 20.0, rng);
  auto surveys = survey(truth, kCorners, 12.0, 0.03, 0.01, rng);
  const AgreedFrame a = agree_frame(surveys, kCorners, FrameNoise{0.03, 0.01});
  std::reverse(surveys.begin(), surveys.end());
  for (auto& s : surveys) std::reverse(s.robots.begin(), s.robots.end());
  const AgreedFrame b = agree_frame(surveys, kCorners, FrameNoise{0.03, 0.01});
  EXPECT_EQ(a.reference, b.reference);
  for (std::size_t i = 0; i < truth.size(); ++i) {
    EXPECT_EQ(a.field_poses[i].position, b.field_poses[i].position);
    EXPECT_EQ(a.field_poses[i].heading, b.field_poses[i].heading);
  }
}

}  // namespace
}  // namespace swarm
