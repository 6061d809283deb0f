#include "deploy/bridge/diff_drive.hpp"

#include <algorithm>
#include <cmath>

namespace swarm::bridge {

WheelSpeeds wheel_speeds_for(const Vec2& v, double theta, const DiffDriveLimits& limits) {
  const double speed = v.norm();
  if (speed < 1e-12) return {};
  const Vec2 heading(std::cos(theta), std::sin(theta));
  const double error = std::atan2(heading.x() * v.y() - heading.y() * v.x(), heading.dot(v));
  // Forward only when nearly aligned: a robot driving off its command's direction could
  // close on a neighbour the agent kept clear of (its clearance holds for the commanded
  // displacement), so beyond kMaxDriveError it turns in place first.
  const double forward = std::abs(error) <= kMaxDriveError ? heading.dot(v) : 0.0;
  const double omega = limits.turn_gain * error;
  WheelSpeeds w{forward - omega * limits.wheel_base / 2.0, forward + omega * limits.wheel_base / 2.0};
  const double top = std::max(std::abs(w.left), std::abs(w.right));
  if (top > limits.max_wheel_speed) {
    const double scale = limits.max_wheel_speed / top;
    w.left *= scale;
    w.right *= scale;
  }
  return w;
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

}  // namespace swarm::bridge
