#include "idl/dds/convert.hpp"

#include <algorithm>

#include <cmath>

namespace swarm::dds {
namespace {

bool finite(double v) { return std::isfinite(v); }

std::string target_id_error(int id, const SampleLimits& limits) {
  if (std::binary_search(limits.target_ids.begin(), limits.target_ids.end(), id)) return "";
  return "target " + std::to_string(id) + " is not a target of the scenario";
}

std::string robot_id_error(int id, const SampleLimits& limits) {
  if (id < 0 || id >= limits.robot_count) {
    return "robot_id " + std::to_string(id) + " out of range [0, " + std::to_string(limits.robot_count) + ")";
  }
  return {};
}

std::vector<swarm_dds::RangeBearing> to_readings(const std::vector<RangeBearing>& in) {
  std::vector<swarm_dds::RangeBearing> out;
  out.reserve(in.size());
  for (const auto& r : in) {
    swarm_dds::RangeBearing s;
    s.id(r.id);
    s.range(r.range);
    s.bearing(r.bearing);
    out.push_back(s);
  }
  return out;
}

std::string from_readings(const std::vector<swarm_dds::RangeBearing>& in, const SampleLimits& limits,
                          const char* what, std::vector<RangeBearing>& out) {
  if (in.size() > limits.max_readings) {
    return std::string(what) + ": " + std::to_string(in.size()) + " readings, more than " +
           std::to_string(limits.max_readings);
  }
  for (const auto& s : in) {
    if (!finite(s.range()) || !finite(s.bearing()) || s.range() < 0.0) {
      return std::string(what) + ": non-finite or negative reading of id " + std::to_string(s.id());
    }
    out.push_back(RangeBearing{s.id(), s.range(), s.bearing()});
  }
  return {};
}

/// Ids of readings: robots of the mission other than the sensing one, targets of the
/// scenario; ranges: neighbours and target bodies within the proximity range.
std::string reading_ids_error(const SensingFrame& frame, int self, const SampleLimits& limits) {
  for (const auto& n : frame.neighbours) {
    if (auto e = robot_id_error(n.id, limits); !e.empty()) return "neighbours: " + e;
    if (n.id == self) return "neighbours: the sensing robot itself";
    if (n.range > limits.proximity_range * (1.0 + 1e-9)) {
      return "neighbours: robot " + std::to_string(n.id) + " at " + std::to_string(n.range) + " m, beyond the proximity range";
    }
  }
  for (const auto* list : {&frame.targets, &frame.target_bodies}) {
    for (const auto& t : *list) {
      if (auto e = target_id_error(t.id, limits); !e.empty()) return (list == &frame.targets ? "targets: " : "target_bodies: ") + e;
    }
  }
  for (const auto& t : frame.target_bodies) {
    if (t.range > limits.proximity_range * (1.0 + 1e-9)) {
      return "target_bodies: target " + std::to_string(t.id) + " beyond the proximity range";
    }
  }
  return {};
}

/// Ranging readings (localization RELATIVE): robots of the mission other than `self`
/// (-1: none is self) or markers, within the ranging range.
std::string ranging_error(const std::vector<RangeBearing>& readings, bool markers, int self, const SampleLimits& limits,
                          const char* what) {
  for (const auto& r : readings) {
    if (markers) {
      if (r.id < 0 || r.id >= limits.marker_count) {
        return std::string(what) + ": marker " + std::to_string(r.id) + " of " + std::to_string(limits.marker_count);
      }
    } else {
      if (auto e = robot_id_error(r.id, limits); !e.empty()) return std::string(what) + ": " + e;
      if (r.id == self) return std::string(what) + ": the sensing robot itself";
    }
    if (r.range > limits.ranging_range * (1.0 + 1e-9)) {
      return std::string(what) + ": id " + std::to_string(r.id) + " at " + std::to_string(r.range) +
             " m, beyond the ranging range";
    }
  }
  return {};
}

std::vector<swarm_dds::ObstacleReading> to_obstacle_readings(const std::vector<ObstacleReading>& in) {
  std::vector<swarm_dds::ObstacleReading> out;
  out.reserve(in.size());
  for (const auto& r : in) {
    swarm_dds::ObstacleReading s;
    s.bearing(r.bearing);
    s.range(r.range);
    out.push_back(s);
  }
  return out;
}

std::string from_obstacle_readings(const std::vector<swarm_dds::ObstacleReading>& in, const SampleLimits& limits,
                                   std::vector<ObstacleReading>& out) {
  if (in.size() > limits.obstacle_rays) {
    return "obstacles: " + std::to_string(in.size()) + " readings from a ring of " + std::to_string(limits.obstacle_rays) +
           " rays";
  }
  for (const auto& s : in) {
    if (!finite(s.range()) || !finite(s.bearing()) || s.range() < 0.0 || s.range() > limits.sensing_range * (1.0 + 1e-9)) {
      return "obstacles: reading out of [0, R] or non-finite (bearing " + std::to_string(s.bearing()) + ")";
    }
    out.push_back(ObstacleReading{s.bearing(), s.range()});
  }
  return {};
}

}  // namespace

swarm_dds::Sensing to_sample(const SensingFrame& frame, const std::vector<RobotId>& live_robots) {
  swarm_dds::Sensing s;
  s.robot_id(frame.robot);
  s.step(frame.step);
  s.phase(0);
  s.x(frame.odometry.position.x());
  s.y(frame.odometry.position.y());
  s.theta(frame.odometry.heading);
  s.neighbours(to_readings(frame.neighbours));
  s.targets(to_readings(frame.targets));
  s.target_bodies(to_readings(frame.target_bodies));
  s.obstacles(to_obstacle_readings(frame.obstacles));
  s.live_robots(std::vector<uint16_t>(live_robots.begin(), live_robots.end()));
  s.applied_command_step(static_cast<std::uint32_t>(frame.applied_command_step));
  s.ranged_robots(to_readings(frame.ranged_robots));
  s.markers(to_readings(frame.markers));
  return s;
}

Checked<std::pair<SensingFrame, std::vector<RobotId>>> from_sample(const swarm_dds::Sensing& s,
                                                                    const SampleLimits& limits) {
  Checked<std::pair<SensingFrame, std::vector<RobotId>>> out;
  if (out.error = robot_id_error(s.robot_id(), limits); !out.error.empty()) return out;
  if (!finite(s.x()) || !finite(s.y()) || !finite(s.theta())) {
    out.error = "non-finite odometry";
    return out;
  }
  SensingFrame frame;
  frame.robot = s.robot_id();
  frame.step = s.step();
  frame.odometry.position = Vec2(s.x(), s.y());
  frame.odometry.heading = s.theta();
  if (s.applied_command_step() > s.step()) {
    out.error = "applied command of step " + std::to_string(s.applied_command_step()) + " after the frame's step " +
                std::to_string(s.step());
    return out;
  }
  frame.applied_command_step = s.applied_command_step();
  if (out.error = from_readings(s.neighbours(), limits, "neighbours", frame.neighbours); !out.error.empty()) return out;
  if (out.error = from_readings(s.targets(), limits, "targets", frame.targets); !out.error.empty()) return out;
  if (out.error = from_readings(s.target_bodies(), limits, "target_bodies", frame.target_bodies); !out.error.empty()) {
    return out;
  }
  if (out.error = reading_ids_error(frame, s.robot_id(), limits); !out.error.empty()) return out;
  if (out.error = from_obstacle_readings(s.obstacles(), limits, frame.obstacles); !out.error.empty()) return out;
  if (out.error = from_readings(s.ranged_robots(), limits, "ranged_robots", frame.ranged_robots); !out.error.empty()) {
    return out;
  }
  if (out.error = from_readings(s.markers(), limits, "markers", frame.markers); !out.error.empty()) return out;
  if (out.error = ranging_error(frame.ranged_robots, false, s.robot_id(), limits, "ranged_robots"); !out.error.empty()) {
    return out;
  }
  if (out.error = ranging_error(frame.markers, true, -1, limits, "markers"); !out.error.empty()) return out;
  if (s.live_robots().size() > static_cast<std::size_t>(limits.robot_count)) {
    out.error = "live_robots lists " + std::to_string(s.live_robots().size()) + " ids";
    return out;
  }
  // Every frame lists every live robot: checked without building a string per id.
  std::vector<RobotId> live;
  live.reserve(s.live_robots().size());
  for (auto id : s.live_robots()) {
    if (id >= limits.robot_count) {
      out.error = robot_id_error(id, limits);
      return out;
    }
    live.push_back(id);
  }
  if (s.joining().size() > static_cast<std::size_t>(limits.robot_count)) {
    out.error = "joining lists " + std::to_string(s.joining().size()) + " ids";
    return out;
  }
  for (auto id : s.joining()) {
    if (id >= limits.robot_count) {
      out.error = robot_id_error(id, limits);
      return out;
    }
  }
  out.value.emplace(std::move(frame), std::move(live));
  return out;
}

swarm_dds::Command to_sample(RobotId robot, Step step, const VelocityCommand& command) {
  swarm_dds::Command c;
  c.robot_id(robot);
  c.step(step);
  c.vx(command.velocity.x());
  c.vy(command.velocity.y());
  c.mode(static_cast<uint8_t>(command.mode));
  c.has_estimate(command.has_estimate);
  c.est_x(command.estimate.position.x());
  c.est_y(command.estimate.position.y());
  c.est_theta(command.estimate.heading);
  return c;
}

swarm_dds::Command ready_announcement(RobotId robot) {
  swarm_dds::Command c;
  c.robot_id(robot);
  c.ready(true);
  return c;
}

Checked<std::pair<Step, VelocityCommand>> from_sample(const swarm_dds::Command& c, const SampleLimits& limits) {
  Checked<std::pair<Step, VelocityCommand>> out;
  if (out.error = robot_id_error(c.robot_id(), limits); !out.error.empty()) return out;
  if (c.ready()) {
    out.error = "a ready announcement of robot " + std::to_string(c.robot_id()) + ", not a command";
    return out;
  }
  if (!finite(c.vx()) || !finite(c.vy())) {
    out.error = "non-finite velocity";
    return out;
  }
  if (c.mode() > static_cast<uint8_t>(AgentMode::kFailed)) {
    out.error = "unknown mode " + std::to_string(c.mode());
    return out;
  }
  if (c.has_estimate() && (!finite(c.est_x()) || !finite(c.est_y()) || !finite(c.est_theta()))) {
    out.error = "non-finite pose estimate";
    return out;
  }
  VelocityCommand v;
  v.velocity = Vec2(c.vx(), c.vy());
  v.mode = static_cast<AgentMode>(c.mode());
  v.has_estimate = c.has_estimate();
  v.estimate = Pose2{Vec2(c.est_x(), c.est_y()), c.est_theta()};
  out.value.emplace(c.step(), v);
  return out;
}

swarm_dds::RobotState to_sample(const PeerState& state) {
  swarm_dds::RobotState s;
  s.robot_id(state.robot);
  s.step(state.step);
  s.x(state.pose.position.x());
  s.y(state.pose.position.y());
  s.theta(state.pose.heading);
  s.mode(static_cast<uint8_t>(state.mode));
  s.survey_robots(to_readings(state.survey_robots));
  s.survey_markers(to_readings(state.survey_markers));
  return s;
}

Checked<PeerState> from_sample(const swarm_dds::RobotState& s, const SampleLimits& limits) {
  Checked<PeerState> out;
  if (out.error = robot_id_error(s.robot_id(), limits); !out.error.empty()) return out;
  if (!finite(s.x()) || !finite(s.y()) || !finite(s.theta())) {
    out.error = "non-finite pose";
    return out;
  }
  if (s.mode() > static_cast<uint8_t>(AgentMode::kFailed)) {
    out.error = "unknown mode " + std::to_string(s.mode());
    return out;
  }
  PeerState p;
  p.robot = s.robot_id();
  p.step = s.step();
  p.pose.position = Vec2(s.x(), s.y());
  p.pose.heading = s.theta();
  p.mode = static_cast<AgentMode>(s.mode());
  if (out.error = from_readings(s.survey_robots(), limits, "survey_robots", p.survey_robots); !out.error.empty()) {
    return out;
  }
  if (out.error = from_readings(s.survey_markers(), limits, "survey_markers", p.survey_markers); !out.error.empty()) {
    return out;
  }
  if (out.error = ranging_error(p.survey_robots, false, s.robot_id(), limits, "survey_robots"); !out.error.empty()) {
    return out;
  }
  if (out.error = ranging_error(p.survey_markers, true, -1, limits, "survey_markers"); !out.error.empty()) return out;
  out.value = p;
  return out;
}

swarm_dds::Coverage to_sample(const CoverageDelta& delta) {
  swarm_dds::Coverage c;
  c.robot_id(delta.robot);
  c.step(delta.step);
  c.x(delta.position.x());
  c.y(delta.position.y());
  c.position_sigma(delta.position_sigma);
  c.counts().reserve(delta.counts.size());
  for (const auto& [cell, count] : delta.counts) {
    swarm_dds::CellCount cc;
    cc.cell(cell);
    cc.count(count);
    c.counts().push_back(cc);
  }
  for (const auto& t : delta.sightings) {
    swarm_dds::TargetSighting ts;
    ts.target_id(static_cast<uint16_t>(t.target));
    ts.step(t.step);
    ts.x(t.position.x());
    ts.y(t.position.y());
    c.sightings().push_back(ts);
  }
  c.hits(std::vector<int64_t>(delta.hits.begin(), delta.hits.end()));
  c.disabled(delta.disabled);
  return c;
}

Checked<CoverageDelta> from_sample(const swarm_dds::Coverage& c, const SampleLimits& limits) {
  Checked<CoverageDelta> out;
  if (out.error = robot_id_error(c.robot_id(), limits); !out.error.empty()) return out;
  if (c.counts().size() > limits.cell_count) {
    out.error = "coverage delta of " + std::to_string(c.counts().size()) + " cells, the grid has " +
                std::to_string(limits.cell_count);
    return out;
  }
  if (!finite(c.x()) || !finite(c.y())) {
    out.error = "non-finite position";
    return out;
  }
  if (!finite(c.position_sigma()) || c.position_sigma() < 0.0) {
    out.error = "position_sigma " + std::to_string(c.position_sigma()) + " is not a standard deviation";
    return out;
  }
  CoverageDelta d;
  d.robot = c.robot_id();
  d.position_sigma = c.position_sigma();
  d.step = c.step();
  d.position = Vec2(c.x(), c.y());
  d.counts.reserve(c.counts().size());
  for (const auto& cc : c.counts()) {
    if (cc.cell() >= limits.cell_count) {
      out.error = "cell " + std::to_string(cc.cell()) + " out of range [0, " + std::to_string(limits.cell_count) + ")";
      return out;
    }
    if (!d.counts.empty() && cc.cell() <= d.counts.back().first) {
      out.error = "cells not strictly increasing at " + std::to_string(cc.cell());
      return out;
    }
    d.counts.emplace_back(cc.cell(), cc.count());
  }
  if (c.sightings().size() > limits.max_readings) {
    out.error = "coverage delta with " + std::to_string(c.sightings().size()) + " target sightings (limit " +
                std::to_string(limits.max_readings) + ")";
    return out;
  }
  for (const auto& ts : c.sightings()) {
    if (out.error = target_id_error(ts.target_id(), limits); !out.error.empty()) return out;
    if (!finite(ts.x()) || !finite(ts.y())) {
      out.error = "non-finite position of target " + std::to_string(ts.target_id());
      return out;
    }
    if (ts.step() > d.step) {
      out.error = "sighting of target " + std::to_string(ts.target_id()) + " at step " + std::to_string(ts.step()) +
                  ", after the delta's step " + std::to_string(d.step);
      return out;
    }
    d.sightings.push_back(TargetReport{ts.target_id(), d.robot, ts.step(), Vec2(ts.x(), ts.y())});
  }
  if (c.hits().size() > limits.max_hits) {
    out.error = "coverage delta with " + std::to_string(c.hits().size()) + " obstacle hits (limit " +
                std::to_string(limits.max_hits) + ")";
    return out;
  }
  for (const auto key : c.hits()) {
    if (!limits.hit_raster.valid_hit(key)) {
      out.error = "obstacle hit " + std::to_string(key) + " is no raster point of the field";
      return out;
    }
    if (!d.hits.empty() && key <= d.hits.back()) {
      out.error = "obstacle hits not strictly increasing at " + std::to_string(key);
      return out;
    }
    d.hits.push_back(key);
  }
  d.disabled = c.disabled();
  out.value = std::move(d);
  return out;
}

swarm_dds::TargetReport to_sample(const TargetReport& report) {
  swarm_dds::TargetReport r;
  r.target_id(static_cast<uint16_t>(report.target));
  r.reporter(report.reporter);
  r.step(report.step);
  r.x(report.position.x());
  r.y(report.position.y());
  return r;
}

Checked<TargetReport> from_sample(const swarm_dds::TargetReport& r, const SampleLimits& limits) {
  Checked<TargetReport> out;
  if (out.error = robot_id_error(r.reporter(), limits); !out.error.empty()) return out;
  if (out.error = target_id_error(r.target_id(), limits); !out.error.empty()) return out;
  if (!finite(r.x()) || !finite(r.y())) {
    out.error = "non-finite target position";
    return out;
  }
  out.value = TargetReport{r.target_id(), r.reporter(), r.step(), Vec2(r.x(), r.y())};
  return out;
}

SampleLimits limits_of(const MissionConfig& mission, std::uint32_t cell_count) {
  SampleLimits l;
  l.robot_count = mission.robots.count;
  l.cell_count = cell_count;
  for (const auto& t : mission.targets) l.target_ids.push_back(t.id);
  l.obstacle_rays = mission.obstacles.empty() ? 0 : static_cast<std::size_t>(mission.obstacle_sensing.rays);
  l.sensing_range = mission.obstacle_range();
  const double noise_margin = 6.0 * mission.noise.range_sigma;
  l.proximity_range = mission.proximity_range() + noise_margin;
  if (mission.localization.relative()) {
    l.marker_count = static_cast<int>(mission.markers().size());
    l.ranging_range = mission.ranging_range() + noise_margin;
  }
  l.hit_raster = HitRaster(mission.grid_length() / 8.0, mission.field.width, mission.field.height);
  l.max_hits = 16U * cell_count;
  std::sort(l.target_ids.begin(), l.target_ids.end());
  return l;
}

}  // namespace swarm::dds
