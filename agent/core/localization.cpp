#include "agent/core/localization.hpp"

#include <algorithm>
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

RelativeLocalization::RelativeLocalization(std::vector<Vec2> markers, const NoiseSpec& noise, double marker_gain)
    : markers_(std::move(markers)),
      ranging_{noise.range_sigma, noise.bearing_sigma},
      odometry_sigma_(noise.odometry_sigma),
      heading_sigma_(noise.heading_sigma),
      marker_gain_(marker_gain) {}

void RelativeLocalization::set_start(const Pose2& start, const Pose2& odometry) {
  odometry_in_swarm_ = compose(start, inverse(odometry));
  last_odometry_ = odometry;
  estimate_ = start;
  const double r = std::max(ranging_.range_sigma, kMinRangeSigmaM);
  const double b = std::max(ranging_.bearing_sigma, kMinBearingSigmaRad);
  variance_ = r * r;
  heading_variance_ = b * b;
  placed_ = true;
}

Pose2 RelativeLocalization::own_pose(const SensingFrame& sensing) {
  const double moved = (sensing.odometry.position - last_odometry_.position).norm();
  if (moved > 0.0) {
    // Slip on both axes, and the heading's uncertainty swung over the step.
    variance_ += 2.0 * odometry_sigma_ * odometry_sigma_ + heading_variance_ * moved * moved;
    heading_variance_ += heading_sigma_ * heading_sigma_;
  }
  last_odometry_ = sensing.odometry;
  estimate_ = compose(odometry_in_swarm_, sensing.odometry);
  if (marker_gain_ <= 0.0) return estimate_;
  const auto fix = locate_by_markers(sensing.markers, markers_, estimate_, ranging_);
  if (!fix) return estimate_;
  // A complementary filter: odometry is smooth and drifts, a fix is noisy and does not.
  const double k = marker_gain_;
  estimate_ = Pose2{estimate_.position + k * (fix->position - estimate_.position),
                    wrap_angle(estimate_.heading + k * wrap_angle(fix->heading - estimate_.heading))};
  const double r = std::max(ranging_.range_sigma, kMinRangeSigmaM);
  const double b = std::max(ranging_.bearing_sigma, kMinBearingSigmaRad);
  variance_ = (1.0 - k) * (1.0 - k) * variance_ + k * k * r * r;
  heading_variance_ = (1.0 - k) * (1.0 - k) * heading_variance_ + k * k * b * b;
  odometry_in_swarm_ = compose(estimate_, inverse(sensing.odometry));
  return estimate_;
}

Pose2 RelativeLocalization::correct(const std::vector<PositionFix>& fixes) {
  for (const auto& f : fixes) {
    const double gain = variance_ / (variance_ + std::max(f.variance, 1e-12));
    estimate_.position += gain * (f.position - estimate_.position);
    variance_ *= 1.0 - gain;
  }
  odometry_in_swarm_ = compose(estimate_, inverse(last_odometry_));
  return estimate_;
}

double RelativeLocalization::position_sigma() const { return std::sqrt(variance_); }

double RelativeLocalization::heading_sigma() const { return std::sqrt(heading_variance_); }

double RelativeLocalization::fix_variance(double range, double peer_sigma) const {
  const double r = std::max(ranging_.range_sigma, kMinRangeSigmaM);
  const double b = std::max(ranging_.bearing_sigma, kMinBearingSigmaRad);
  return peer_sigma * peer_sigma + r * r + range * range * (heading_variance_ + b * b);
}

Vec2 RelativeLocalization::to_robot_axes(const Vec2& velocity) const {
  const double c = std::cos(odometry_in_swarm_.heading), s = std::sin(odometry_in_swarm_.heading);
  return Vec2(c * velocity.x() + s * velocity.y(), -s * velocity.x() + c * velocity.y());
}

}  // namespace swarm
