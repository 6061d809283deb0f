#include "agent/core/localization.hpp"

#include <Eigen/Eigenvalues>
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

RelativeLocalization::RelativeLocalization(std::vector<Vec2> markers, const NoiseSpec& noise)
    : markers_(std::move(markers)),
      range_sigma_(std::max(noise.range_sigma, kMinRangeSigmaM)),
      bearing_sigma_(std::max(noise.bearing_sigma, kMinBearingSigmaRad)),
      odometry_sigma_(noise.odometry_sigma),
      heading_step_sigma_(noise.heading_sigma) {}

void RelativeLocalization::set_start(const Pose2& start, const Pose2& odometry) {
  last_odometry_ = odometry;
  estimate_ = start;
  covariance_ =
      Eigen::Vector3d(range_sigma_ * range_sigma_, range_sigma_ * range_sigma_, bearing_sigma_ * bearing_sigma_)
          .asDiagonal();
  placed_ = true;
}

Pose2 RelativeLocalization::own_pose(const SensingFrame& sensing) {
  // Predict: the odometry's motion since the last frame, in the robot's frame then.
  const Pose2 motion = compose(inverse(last_odometry_), sensing.odometry);
  last_odometry_ = sensing.odometry;
  const Vec2 turned = rotated(motion.position, estimate_.heading);
  estimate_ = compose(estimate_, motion);
  if (motion.position.squaredNorm() > 0.0) {
    Eigen::Matrix3d f = Eigen::Matrix3d::Identity();
    f(0, 2) = -turned.y();
    f(1, 2) = turned.x();
    // Slip on both axes and a heading error per step moved (a robot that stands does not slip).
    const Eigen::Matrix3d q = Eigen::Vector3d(odometry_sigma_ * odometry_sigma_, odometry_sigma_ * odometry_sigma_,
                                              heading_step_sigma_ * heading_step_sigma_)
                                  .asDiagonal();
    covariance_ = f * covariance_ * f.transpose() + q;
  }
  // Update: each marker in view, in the order the readings come (the world's, by id).
  for (const auto& r : sensing.markers) {
    if (r.id < 0 || static_cast<std::size_t>(r.id) >= markers_.size() || !(r.range > 0.0)) continue;
    update(markers_[static_cast<std::size_t>(r.id)], 0.0, r);
  }
  return estimate_;
}

Pose2 RelativeLocalization::correct(const std::vector<PeerSighting>& sightings) {
  for (const auto& s : sightings) {
    if (s.reading.range > 0.0) update(s.position, s.sigma * s.sigma, s.reading);
  }
  return estimate_;
}

void RelativeLocalization::update(const Vec2& point, double point_variance, const RangeBearing& reading) {
  const Vec2 d = point - estimate_.position;
  const double q = d.squaredNorm();
  if (!(q > 0.0)) return;
  const double range = std::sqrt(q);
  // h(x) = (|d|, atan2(d) - heading) and its Jacobian in (x, y, heading).
  Eigen::Matrix<double, 2, 3> h;
  h << -d.x() / range, -d.y() / range, 0.0, d.y() / q, -d.x() / q, -1.0;
  // The point's own uncertainty enters along the ray as range and across it as bearing.
  Eigen::Matrix2d noise;
  noise << range_sigma_ * range_sigma_ + point_variance, 0.0, 0.0, bearing_sigma_ * bearing_sigma_ + point_variance / q;
  const Eigen::Vector2d innovation(reading.range - range,
                                   wrap_angle(reading.bearing - (std::atan2(d.y(), d.x()) - estimate_.heading)));
  const Eigen::Matrix2d s = h * covariance_ * h.transpose() + noise;
  const Eigen::Matrix<double, 3, 2> gain = covariance_ * h.transpose() * s.inverse();
  const Eigen::Vector3d step = gain * innovation;
  estimate_.position += step.head<2>();
  estimate_.heading = wrap_angle(estimate_.heading + step.z());
  // Joseph form: stays symmetric and positive definite in floating point.
  const Eigen::Matrix3d ikh = Eigen::Matrix3d::Identity() - gain * h;
  covariance_ = ikh * covariance_ * ikh.transpose() + gain * noise * gain.transpose();
}

double RelativeLocalization::position_sigma() const {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(covariance_.topLeftCorner<2, 2>());
  return std::sqrt(std::max(0.0, eig.eigenvalues().maxCoeff()));
}

double RelativeLocalization::heading_sigma() const { return std::sqrt(std::max(0.0, covariance_(2, 2))); }

Vec2 RelativeLocalization::to_robot_axes(const Vec2& velocity) const {
  // The odometry frame's heading in the swarm frame.
  const double offset = wrap_angle(estimate_.heading - last_odometry_.heading);
  const double c = std::cos(offset), s = std::sin(offset);
  return Vec2(c * velocity.x() + s * velocity.y(), -s * velocity.x() + c * velocity.y());
}

}  // namespace swarm
