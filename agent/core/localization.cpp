#include "agent/core/localization.hpp"

#include <cmath>
#include <utility>

#include "common/angles.hpp"

namespace swarm {
namespace {

/// Robot-frame range and bearing to an offset in the swarm frame's axes.
template <typename Reading>
std::vector<Vec2> swarm_axes_offsets(const std::vector<Reading>& readings, const Pose2& own) {
  std::vector<Vec2> out;
  out.reserve(readings.size());
  for (const auto& n : readings) {
    const double angle = own.heading + n.bearing;
    out.emplace_back(n.range * std::cos(angle), n.range * std::sin(angle));
  }
  return out;
}

}  // namespace

std::vector<Vec2> Localization::offsets(const std::vector<RangeBearing>& readings, const Pose2& own) const {
  return swarm_axes_offsets(readings, own);
}

std::vector<Vec2> Localization::offsets(const std::vector<ObstacleReading>& readings, const Pose2& own) const {
  return swarm_axes_offsets(readings, own);
}

RelativeLocalization::RelativeLocalization(std::vector<Vec2> markers, FrameNoise noise, double marker_gain)
    : markers_(std::move(markers)), noise_(noise), marker_gain_(marker_gain) {}

void RelativeLocalization::set_start(const Pose2& start, const Pose2& odometry) {
  odometry_in_swarm_ = compose(start, inverse(odometry));
  placed_ = true;
}

Pose2 RelativeLocalization::own_pose(const SensingFrame& sensing) {
  const Pose2 dead_reckoned = compose(odometry_in_swarm_, sensing.odometry);
  if (marker_gain_ <= 0.0) return dead_reckoned;
  const auto fix = locate_by_markers(sensing.markers, markers_, dead_reckoned, noise_);
  if (!fix) return dead_reckoned;
  // A complementary filter: odometry is smooth and drifts, a fix is noisy and does not.
  const Pose2 corrected{dead_reckoned.position + marker_gain_ * (fix->position - dead_reckoned.position),
                        wrap_angle(dead_reckoned.heading + marker_gain_ * wrap_angle(fix->heading - dead_reckoned.heading))};
  odometry_in_swarm_ = compose(corrected, inverse(sensing.odometry));
  return corrected;
}

Vec2 RelativeLocalization::to_robot_axes(const Vec2& velocity) const {
  const double c = std::cos(odometry_in_swarm_.heading), s = std::sin(odometry_in_swarm_.heading);
  return Vec2(c * velocity.x() + s * velocity.y(), -s * velocity.x() + c * velocity.y());
}

}  // namespace swarm
