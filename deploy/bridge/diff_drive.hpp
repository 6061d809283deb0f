#pragma once
/// A differential-drive robot, as swarm_bridge_sim simulates it: two wheels `wheel_base`
/// apart, each at most `max_wheel_speed`. Pure functions over Eigen types.
#include "common/types.hpp"

namespace swarm::bridge {

/// Heading error (rad) beyond which the robot turns in place instead of driving.
inline constexpr double kMaxDriveError = 0.8;

struct DiffDriveLimits {
  /// Distance between the wheels (m).
  double wheel_base = 0.1;
  /// Speed limit of each wheel (m/s).
  double max_wheel_speed = 1.0;
  /// Turn rate (rad/s) per rad of heading error.
  double turn_gain = 20.0;
};

/// Wheel speeds (m/s), left and right.
struct WheelSpeeds {
  double left = 0.0;
  double right = 0.0;
};

/// The wheel speeds that follow the agent's velocity `v` (m/s, mission frame) from
/// heading `theta` (rad): turn toward v at turn_gain, drive along the heading by v's
/// component on it once within kMaxDriveError of v (never backwards, never far off it), and
/// scale both wheels down together so neither exceeds its limit (the turn is kept).
WheelSpeeds wheel_speeds_for(const Vec2& v, double theta, const DiffDriveLimits& limits);

/// The pose after `dt` s at constant wheel speeds (exact arc).
Pose2 integrate(const Pose2& pose, const WheelSpeeds& wheels, double wheel_base, double dt);

}  // namespace swarm::bridge
