#include "deploy/bridge/diff_drive.hpp"

#include <algorithm>
#include <cmath>

namespace swarm::bridge {

std::vector<DriveSegment> turn_then_drive(const Vec2& v, double theta, const DiffDriveLimits& limits, double dt) {
  const double speed = v.norm();
  if (speed < 1e-12 || dt <= 0.0) return {};
  const Vec2 heading(std::cos(theta), std::sin(theta));
  const double error = std::atan2(heading.x() * v.y() - heading.y() * v.x(), heading.dot(v));
  // Turning in place at full wheel speed: omega = 2 max_wheel_speed / wheel_base.
  const double top_turn_rate = 2.0 * limits.max_wheel_speed / limits.wheel_base;
  const double turn_s = std::abs(error) / top_turn_rate;
  std::vector<DriveSegment> out;
  const double side = error >= 0.0 ? 1.0 : -1.0;  // left wheel back, right forward: counter-clockwise
  if (turn_s >= dt) {
    out.push_back({{-side * limits.max_wheel_speed, side * limits.max_wheel_speed}, dt});
    return out;
  }
  if (turn_s > 0.0) out.push_back({{-side * limits.max_wheel_speed, side * limits.max_wheel_speed}, turn_s});
  const double forward = std::min(speed, limits.max_wheel_speed);
  out.push_back({{forward, forward}, dt - turn_s});
  return out;
}

Pose2 integrate(const Pose2& pose, const WheelSpeeds& wheels, double wheel_base, double dt) {
  const double v = (wheels.left + wheels.right) / 2.0;
  const double omega = (wheels.right - wheels.left) / wheel_base;
  Pose2 out = pose;
  if (std::abs(omega) < 1e-12) {
    out.position += v * dt * Vec2(std::cos(pose.heading), std::sin(pose.heading));
  } else {
    const double turned = pose.heading + omega * dt;
    out.position += (v / omega) * Vec2(std::sin(turned) - std::sin(pose.heading), std::cos(pose.heading) - std::cos(turned));
    out.heading = std::remainder(turned, 2.0 * M_PI);
  }
  return out;
}

Pose2 integrate(Pose2 pose, const std::vector<DriveSegment>& segments, double wheel_base) {
  for (const auto& s : segments) pose = integrate(pose, s.wheels, wheel_base, s.dt);
  return pose;
}

}  // namespace swarm::bridge
