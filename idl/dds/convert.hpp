#pragma once
/// Conversions between IDL samples and the cores' plain structs, with validation of
/// everything that came from the network: a sample that fails is dropped and counted
/// by the caller, never trusted.
#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "common/messages.hpp"
#include "common/hit_raster.hpp"
#include "common/mission.hpp"
#include "swarm.h"

namespace swarm::dds {

/// Limits a received sample is checked against.
struct SampleLimits {
  int robot_count = 0;
  std::uint32_t cell_count = 0;
  /// Largest neighbour / target list accepted in one sensing sample.
  std::size_t max_readings = 1024;
  /// The scenario's target ids, sorted: a report or sighting of any other is rejected.
  std::vector<int> target_ids;
  /// Rays of the proximity ring (the most obstacle readings a sample may carry) and
  /// their reach (m, the longest reading).
  std::size_t obstacle_rays = 0;
  double sensing_range = 0.0;
  /// Reach (m) of the collision-avoidance sensing: the farthest neighbour or target body
  /// (noisy ranges may pass it by 6 sigma).
  double proximity_range = 0.0;
  /// localization RELATIVE: the markers (their ids are 0..marker_count-1) and the reach
  /// (m) of the ranging to robots and markers (noise margin included, as above).
  int marker_count = 0;
  double ranging_range = 0.0;
  /// The raster of shared obstacle hits (ObstacleMap), and the most hits a delta may carry.
  HitRaster hit_raster{1.0, 0.0, 0.0};
  std::size_t max_hits = 0;
};

/// The limits of a mission: its robots, grid cells and targets.
SampleLimits limits_of(const MissionConfig& mission, std::uint32_t cell_count);

/// Result of a conversion: the value, or why the sample was rejected.
template <class T>
struct Checked {
  std::optional<T> value;
  std::string error;
};

swarm_dds::Sensing to_sample(const SensingFrame& frame, const std::vector<RobotId>& live_robots);
/// @returns the frame and the world's live robots, or an error.
Checked<std::pair<SensingFrame, std::vector<RobotId>>> from_sample(const swarm_dds::Sensing& s,
                                                                    const SampleLimits& limits);

swarm_dds::Command to_sample(RobotId robot, Step step, const VelocityCommand& command);
/// @returns the step and command, or an error (also for a ready announcement: it commands nothing).
Checked<std::pair<Step, VelocityCommand>> from_sample(const swarm_dds::Command& c, const SampleLimits& limits);
/// A lockstep agent's word to the world, on the command topic before step 0, that it has
/// matched every peer endpoint: the world starts step 0 once every agent said so.
swarm_dds::Command ready_announcement(RobotId robot);
/// An agent repeats its ready announcement this often until its first sensing comes, so
/// that one lost sample cannot stall the start (the world takes a repeat as the same
/// word). Whether one was ever lost is not known: at 100 agents the discovery server had
/// half of them ready after 150 s, which a lost announcement and unfinished matching would
/// both explain.
inline constexpr std::chrono::milliseconds kReadyRepeatPeriod{500};

swarm_dds::RobotState to_sample(const PeerState& state);
Checked<PeerState> from_sample(const swarm_dds::RobotState& s, const SampleLimits& limits);

swarm_dds::Coverage to_sample(const CoverageDelta& delta);
Checked<CoverageDelta> from_sample(const swarm_dds::Coverage& c, const SampleLimits& limits);

swarm_dds::TargetReport to_sample(const TargetReport& report);
Checked<TargetReport> from_sample(const swarm_dds::TargetReport& r, const SampleLimits& limits);

}  // namespace swarm::dds
