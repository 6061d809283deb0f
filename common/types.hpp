#pragma once
/// Basic value types of the swarm. Frames: unless a name says otherwise, positions are
/// in the mission frame (metres, x right, y up, origin at the field's lower-left corner).
#include <Eigen/Core>
#include <cstdint>

namespace swarm {

using Vec2 = Eigen::Vector2d;
/// Robot identifier, 0 .. robots-1.
using RobotId = std::uint16_t;
/// Index of a grid cell: row * cols + col.
using CellIndex = std::uint32_t;
/// World step number; step 0 is the initial placement.
using Step = std::uint32_t;

/// Planar pose: position (m) and heading (rad, counter-clockwise from +x).
struct Pose2 {
  Vec2 position{0.0, 0.0};
  double heading = 0.0;
};

/// Operating mode of an agent (robot_state, idl/dds/swarm.idl).
enum class AgentMode : std::uint8_t { kSearching = 0, kLeading = 1, kTrapping = 2, kFinished = 3, kFailed = 4 };

/// Velocity command in the mission frame (m per step).
struct VelocityCommand {
  Vec2 velocity{0.0, 0.0};
  /// What the agent was doing when it decided: the world only records it (pictures).
  AgentMode mode = AgentMode::kSearching;
  /// localization { mode: RELATIVE }: the agent's pose estimate (mission frame) when it
  /// decided, which the world logs against the truth; `velocity` is then in the robot's
  /// odometry frame. None in MISSION mode.
  bool has_estimate = false;
  Pose2 estimate = {};
};

}  // namespace swarm
