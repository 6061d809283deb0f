#pragma once
/// A differential-drive robot, as swarm_bridge_sim simulates it: two wheels `wheel_base`
/// apart, each at most `max_wheel_speed`. Pure functions over Eigen types.
#include <vector>

#include "common/types.hpp"

namespace swarm::bridge {

struct DiffDriveLimits {
  /// Distance between the wheels (m).
  double wheel_base = 0.1;
  /// Speed limit of each wheel (m/s).
  double max_wheel_speed = 1.0;
};

/// Wheel speeds (m/s), left and right.
struct WheelSpeeds {
  double left = 0.0;
  double right = 0.0;
};

/// The wheels held at constant speeds for `dt` s.
struct DriveSegment {
  WheelSpeeds wheels;
  double dt = 0.0;
};

/// How the robot follows the agent's velocity `v` (m/s, mission frame) from heading
/// `theta` (rad) for `dt` s: it turns in place toward v at full wheel speed, then drives
/// straight along v for the rest of the period at |v| (at most max_wheel_speed). So its
/// displacement is v dt scaled by a factor in [0, 1], never off v's direction: the agent
/// kept that line clear of its neighbours, and an arc that turns while it drives would
/// leave it (toward a neighbour, by up to half the step at 0.8 rad off). A turn that
/// takes the whole period leaves the robot where it was.
/// @return the segments, in order (none for v = 0)
std::vector<DriveSegment> turn_then_drive(const Vec2& v, double theta, const DiffDriveLimits& limits, double dt);

/// The pose after `dt` s at constant wheel speeds (exact arc).
Pose2 integrate(const Pose2& pose, const WheelSpeeds& wheels, double wheel_base, double dt);

/// The pose after the segments, in order.
Pose2 integrate(Pose2 pose, const std::vector<DriveSegment>& segments, double wheel_base);

}  // namespace swarm::bridge
