// Validation of samples received over DDS (idl/dds/convert.cpp): no participant needed.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "idl/dds/convert.hpp"
#include "idl/dds/dds_node.hpp"

namespace swarm {
namespace {

const dds::SampleLimits kLimits{5, 100, 16, {4, 9}, 0, 0.0, 2.5};

TEST(Samples, RoundTripOfACoverageDelta) {
  CoverageDelta d{2, 30, Vec2(0.5, 1.5), {{1, 1}, {5, 3}}, {TargetReport{4, 2, 27, Vec2(3.0, 4.0)}}, {}};
  const auto back = dds::from_sample(dds::to_sample(d), kLimits);
  ASSERT_TRUE(back.value) << back.error;
  EXPECT_EQ(back.value->robot, 2);
  EXPECT_EQ(back.value->step, 30u);
  EXPECT_EQ(back.value->counts, d.counts);
  EXPECT_EQ(back.value->position, d.position);
  ASSERT_EQ(back.value->sightings.size(), 1u);
  EXPECT_EQ(back.value->sightings[0].target, 4);
  EXPECT_EQ(back.value->sightings[0].reporter, 2);  // the sender, whatever the sample says
  EXPECT_EQ(back.value->sightings[0].step, 27u);
  EXPECT_EQ(back.value->sightings[0].position, Vec2(3.0, 4.0));
}

TEST(Samples, ObstacleHitsRoundTripAndBadOnesAreRejected) {
  dds::SampleLimits limits = kLimits;
  limits.hit_raster = HitRaster(0.1, 10.0, 10.0);
  limits.max_hits = 3;
  const HitRaster& r = limits.hit_raster;
  CoverageDelta d{2, 30, Vec2(0.5, 1.5), {}, {},
                  {HitRaster::hit_key(r.key_of(Vec2(1.0, 1.0)), 0.3), HitRaster::hit_key(r.key_of(Vec2(2.0, 5.0)), -2.0)}};
  const auto back = dds::from_sample(dds::to_sample(d), limits);
  ASSERT_TRUE(back.value) << back.error;
  EXPECT_EQ(back.value->hits, d.hits);
  const auto inside = HitRaster::hit_key(r.key_of(Vec2(3.0, 3.0)), 1.0);
  for (const std::vector<std::int64_t>& bad :
       {std::vector<std::int64_t>{inside, HitRaster::hit_key(r.key_of(Vec2(12.0, 3.0)), 1.0)},
        std::vector<std::int64_t>{inside, -1},
        std::vector<std::int64_t>{inside, inside}, std::vector<std::int64_t>{1, 2, 3, 4}}) {
    d.hits = bad;
    const auto rejected = dds::from_sample(dds::to_sample(d), limits);
    EXPECT_FALSE(rejected.value);
    EXPECT_NE(rejected.error.find("obstacle hit"), std::string::npos) << rejected.error;
  }
}

TEST(Samples, RejectsBadSightings) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CoverageDelta d{2, 30, Vec2(0.5, 1.5), {}, {TargetReport{4, 2, 30, Vec2(nan, 4.0)}}, {}};
  EXPECT_FALSE(dds::from_sample(dds::to_sample(d), kLimits).value);
  d.sightings.assign(17, TargetReport{4, 2, 30, Vec2(1.0, 1.0)});  // above max_readings
  EXPECT_FALSE(dds::from_sample(dds::to_sample(d), kLimits).value);
  d.sightings.assign(1, TargetReport{4, 2, 31, Vec2(1.0, 1.0)});  // from the future
  EXPECT_FALSE(dds::from_sample(dds::to_sample(d), kLimits).value);
  d.sightings.assign(1, TargetReport{5, 2, 30, Vec2(1.0, 1.0)});  // not a target of the scenario
  const auto unknown = dds::from_sample(dds::to_sample(d), kLimits);
  EXPECT_FALSE(unknown.value);
  EXPECT_NE(unknown.error.find("target 5"), std::string::npos) << unknown.error;
  EXPECT_FALSE(dds::from_sample(dds::to_sample(TargetReport{5, 1, 3, Vec2(1.0, 1.0)}), kLimits).value);
  EXPECT_TRUE(dds::from_sample(dds::to_sample(TargetReport{9, 1, 3, Vec2(1.0, 1.0)}), kLimits).value);
}

TEST(Samples, RejectsBadCoverage) {
  EXPECT_FALSE(dds::from_sample(dds::to_sample(CoverageDelta{7, 0, Vec2(0.5, 1.5), {}, {}, {}}), kLimits).value);       // robot id
  EXPECT_FALSE(dds::from_sample(dds::to_sample(CoverageDelta{1, 0, Vec2(0.5, 1.5), {{100, 1}}, {}, {}}), kLimits).value);  // cell
  EXPECT_FALSE(dds::from_sample(dds::to_sample(CoverageDelta{1, 0, Vec2(0.5, 1.5), {{5, 1}, {5, 2}}, {}, {}}), kLimits).value);
}

TEST(Samples, RejectsNonFiniteCommandsAndPoses) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  VelocityCommand v;
  v.velocity = Vec2(nan, 0.0);
  EXPECT_FALSE(dds::from_sample(dds::to_sample(1, 0, v), kLimits).value);
  PeerState s;
  s.robot = 1;
  s.pose.position = Vec2(0.0, std::numeric_limits<double>::infinity());
  EXPECT_FALSE(dds::from_sample(dds::to_sample(s), kLimits).value);
  s.pose.position = Vec2(1.0, 2.0);
  EXPECT_TRUE(dds::from_sample(dds::to_sample(s), kLimits).value);
}

TEST(Samples, AReadyAnnouncementIsNoCommand) {
  const swarm_dds::Command ready = dds::ready_announcement(3);
  EXPECT_TRUE(ready.ready());
  EXPECT_EQ(ready.robot_id(), 3);
  const auto checked = dds::from_sample(ready, kLimits);
  EXPECT_FALSE(checked.value);
  EXPECT_NE(checked.error.find("ready announcement of robot 3"), std::string::npos) << checked.error;
  EXPECT_FALSE(dds::to_sample(3, 0, VelocityCommand{}).ready());  // commands are not
}

TEST(Samples, RejectsOversizedOrBadSensing) {
  SensingFrame f;
  f.robot = 1;
  f.neighbours.assign(17, RangeBearing{0, 1.0, 0.0});
  EXPECT_FALSE(dds::from_sample(dds::to_sample(f, {0, 1}), kLimits).value);
  f.neighbours.assign(2, RangeBearing{0, 1.0, 0.0});
  EXPECT_TRUE(dds::from_sample(dds::to_sample(f, {0, 1}), kLimits).value);
  const auto unknown_live = dds::from_sample(dds::to_sample(f, {0, 9}), kLimits);
  EXPECT_FALSE(unknown_live.value);
  EXPECT_NE(unknown_live.error.find("robot_id 9 out of range"), std::string::npos) << unknown_live.error;
  auto joining = dds::to_sample(f, {0, 1});
  joining.joining({1, 5});
  const auto unknown_joining = dds::from_sample(joining, kLimits);
  EXPECT_FALSE(unknown_joining.value);
  EXPECT_NE(unknown_joining.error.find("robot_id 5 out of range"), std::string::npos) << unknown_joining.error;
  f.neighbours[0].range = -1.0;
  EXPECT_FALSE(dds::from_sample(dds::to_sample(f, {0, 1}), kLimits).value);
}

TEST(Samples, SensingWithUnknownIdsOrBeyondTheProximityRangeIsRejected) {
  SensingFrame f;
  f.robot = 1;
  f.neighbours = {RangeBearing{0, 2.4, 0.0}};
  f.targets = {RangeBearing{4, 0.5, 0.0}};
  f.target_bodies = {RangeBearing{4, 0.5, 0.0}, RangeBearing{9, 2.5, 1.0}};
  const auto ok = dds::from_sample(dds::to_sample(f, {0, 1}), kLimits);
  ASSERT_TRUE(ok.value) << ok.error;
  ASSERT_EQ(ok.value->first.target_bodies.size(), 2u);
  EXPECT_EQ(ok.value->first.target_bodies[1].id, 9);
  EXPECT_EQ(ok.value->first.target_bodies[1].range, 2.5);
  // Each change of the good frame makes it rejected, naming what is wrong.
  const std::vector<std::pair<std::function<void(SensingFrame&)>, std::string>> cases{
      {[](SensingFrame& b) { b.neighbours[0].id = 5; }, "neighbours: robot_id 5"},  // robots 0..4
      {[](SensingFrame& b) { b.neighbours[0].id = 1; }, "neighbours: the sensing robot"},
      {[](SensingFrame& b) { b.neighbours[0].range = 2.6; }, "beyond the proximity range"},
      {[](SensingFrame& b) { b.targets[0].id = 5; }, "targets: target 5"},
      {[](SensingFrame& b) { b.target_bodies[1].id = 3; }, "target_bodies: target 3"},
      {[](SensingFrame& b) { b.target_bodies[1].range = 3.0; }, "target_bodies: target 9 beyond"},
      {[](SensingFrame& b) { b.target_bodies[0].bearing = std::nan(""); }, "target_bodies: non-finite"}};
  for (const auto& [change, what] : cases) {
    SensingFrame bad = f;
    change(bad);
    const auto r = dds::from_sample(dds::to_sample(bad, {0, 1}), kLimits);
    EXPECT_FALSE(r.value) << what;
    EXPECT_NE(r.error.find(what), std::string::npos) << r.error;
  }
}

TEST(Samples, ObstacleReadingsRoundTripAndBadOnesAreRejected) {
  dds::SampleLimits limits = kLimits;
  limits.obstacle_rays = 8;
  limits.sensing_range = 0.8;
  SensingFrame f;
  f.robot = 1;
  f.obstacles = {ObstacleReading{0.5, 0.3}, ObstacleReading{-1.0, 0.8}};
  const auto ok = dds::from_sample(dds::to_sample(f, {0, 1}), limits);
  ASSERT_TRUE(ok.value) << ok.error;
  ASSERT_EQ(ok.value->first.obstacles.size(), 2u);
  EXPECT_EQ(ok.value->first.obstacles[1].bearing, -1.0);
  EXPECT_EQ(ok.value->first.obstacles[1].range, 0.8);
  EXPECT_FALSE(dds::from_sample(dds::to_sample(f, {0, 1}), kLimits).value);  // no obstacles in that scenario
  f.obstacles.assign(9, ObstacleReading{0.0, 0.5});                           // more than the ring's rays
  EXPECT_FALSE(dds::from_sample(dds::to_sample(f, {0, 1}), limits).value);
  for (double bad : {-0.1, 0.9, std::nan("")}) {
    f.obstacles = {ObstacleReading{0.0, bad}};
    const auto r = dds::from_sample(dds::to_sample(f, {0, 1}), limits);
    EXPECT_FALSE(r.value) << bad;
    EXPECT_NE(r.error.find("obstacles"), std::string::npos) << r.error;
  }
}

/// A writer handle as Fast DDS 2.9 makes it: GUID prefix (participant id in bytes 8..11,
/// little-endian), then the entity id.
eprosima::fastrtps::rtps::InstanceHandle_t writer_of(int participant, std::uint8_t entity) {
  eprosima::fastrtps::rtps::InstanceHandle_t h;
  h.value[0] = 0x01;
  h.value[1] = 0x0f;
  h.value[8] = static_cast<std::uint8_t>(participant & 0xff);
  h.value[9] = static_cast<std::uint8_t>((participant >> 8) & 0xff);
  h.value[15] = entity;
  return h;
}

TEST(WriterBinding, OnlyTheRobotsOwnParticipantSpeaksForItEvenFirst) {
  dds::WriterBinding binding;
  // A forged sample of robot 0 comes before robot 0's own first one: refused all the same.
  const std::string why = binding.claim(writer_of(57, 3), 0);
  EXPECT_NE(why.find("participant 57 speaks for robot 0, whose agent is participant 1"), std::string::npos) << why;
  EXPECT_EQ(binding.claim(writer_of(1, 3), 0), "");
  EXPECT_EQ(binding.claim(writer_of(1, 3), 0), "");
  // Robot 0's writer may not speak for robot 1, nor a second writer of robot 0.
  EXPECT_NE(binding.claim(writer_of(1, 3), 1), "");
  EXPECT_NE(binding.claim(writer_of(1, 4), 0), "");
  // Once robot 0's writer is gone (unmatched), a restarted agent's writer may speak.
  binding.release(writer_of(1, 3));
  EXPECT_EQ(binding.claim(writer_of(1, 4), 0), "");
}

TEST(WriterBinding, SensingComesFromTheWorldsParticipantOnly) {
  dds::WriterBinding binding(dds::WriterBinding::Speaker::kWorld);
  EXPECT_NE(binding.claim(writer_of(3, 9), 2), "");  // robot 2's agent is no world
  EXPECT_EQ(binding.claim(writer_of(0, 9), 2), "");
}

TEST(WriterBinding, AgentsPastParticipantId119AreCheckedToo) {
  dds::WriterBinding binding;
  const int robot = 200;  // participant 201, in the next domain's range of ports
  EXPECT_NE(binding.claim(writer_of(140, 3), robot), "");
  EXPECT_EQ(binding.claim(writer_of(201, 3), robot), "");
}

TEST(WriterBinding, BridgesArePlacedByTheMissionsRobotCount) {
  dds::WriterBinding few(dds::WriterBinding::Speaker::kWorldOrBridge, 10);
  EXPECT_EQ(few.claim(writer_of(62, 5), 2), "");  // bridge 2 of 10 robots: 60 + 2
  dds::WriterBinding many(dds::WriterBinding::Speaker::kWorldOrBridge, 100);
  EXPECT_NE(many.claim(writer_of(62, 5), 2), "");  // agent 61's participant
  EXPECT_EQ(many.claim(writer_of(103, 5), 2), "");  // 100 + 1 + 2
}

}  // namespace
}  // namespace swarm
