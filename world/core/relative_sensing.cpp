#include "world/core/relative_sensing.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/angles.hpp"
#include "common/rng.hpp"

namespace swarm {
namespace {

/// Kinds of draw (the counter's key).
enum Kind : std::uint64_t { kStartHeading = 1, kReading = 2, kOdometry = 3 };

double percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(
      std::min<double>(static_cast<double>(values.size() - 1), std::floor(q * static_cast<double>(values.size()))));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

}  // namespace

RangeBearing measure(const Pose2& from, const Vec2& to, int id) {
  const Vec2 d = to - from.position;
  return RangeBearing{id, d.norm(), wrap_angle(std::atan2(d.y(), d.x()) - from.heading)};
}

RelativeSensing::RelativeSensing(const MissionConfig& mission, int robots)
    : seed_(mission.seed),
      noise_(mission.noise),
      markers_(mission.markers()),
      range_(mission.ranging_range()),
      odometry_(static_cast<std::size_t>(robots)) {
  for (int i = 0; i < robots; ++i) {
    // A uniform draw in (-pi, pi] from the counter (53 bits of it).
    const std::uint64_t u = splitmix64(seed_ ^ splitmix64((static_cast<std::uint64_t>(i) << 8U) | kStartHeading));
    const double unit = static_cast<double>(u >> 11U) * 0x1.0p-53;
    start_headings_.push_back(wrap_angle(std::numbers::pi * (2.0 * unit - 1.0)));
  }
}

double RelativeSensing::normal(RobotId id, Step step, std::uint64_t kind, std::uint64_t index) const {
  // Box-Muller from two 53-bit uniforms of a counter keyed by everything that names the draw.
  const std::uint64_t key = splitmix64(seed_ ^ splitmix64(static_cast<std::uint64_t>(step))) ^
                            splitmix64((static_cast<std::uint64_t>(id) << 40U) ^ (kind << 32U) ^ index);
  const double u1 = (static_cast<double>(splitmix64(key) >> 11U) + 1.0) * 0x1.0p-53;  // (0, 1]
  const double u2 = static_cast<double>(splitmix64(key + 1) >> 11U) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

void RelativeSensing::sense(SensingFrame& frame, const Pose2& truth,
                            const std::vector<std::pair<RobotId, Vec2>>& robots) const {
  const RobotId id = frame.robot;
  frame.odometry = odometry_.at(id);
  std::uint64_t index = 0;
  auto noisy = [&](RangeBearing r) {
    r.range = std::max(0.0, r.range + noise_.range_sigma * normal(id, frame.step, kReading, index++));
    r.bearing = wrap_angle(r.bearing + noise_.bearing_sigma * normal(id, frame.step, kReading, index++));
    return r;
  };
  for (auto* readings : {&frame.neighbours, &frame.targets, &frame.target_bodies}) {
    for (RangeBearing& r : *readings) r = noisy(r);
  }
  frame.ranged_robots.clear();
  frame.markers.clear();
  const double r2 = range_ * range_;
  for (const auto& [other, at] : robots) {
    if (other == id || (at - truth.position).squaredNorm() > r2) continue;
    frame.ranged_robots.push_back(noisy(measure(truth, at, other)));
  }
  for (std::size_t m = 0; m < markers_.size(); ++m) {
    if ((markers_[m] - truth.position).squaredNorm() > r2) continue;
    frame.markers.push_back(noisy(measure(truth, markers_[m], static_cast<int>(m))));
  }
}

Vec2 RelativeSensing::to_mission(RobotId id, const Vec2& velocity, const Pose2& truth) const {
  return rotated(velocity, truth.heading - odometry_.at(id).heading);
}

void RelativeSensing::moved(RobotId id, Step step, const Pose2& before, const Pose2& after) {
  Pose2& o = odometry_.at(id);
  const Vec2 body = rotated(after.position - before.position, -before.heading);
  const bool moving = body.squaredNorm() > 1e-24;
  const double n = moving ? 1.0 : 0.0;  // a robot that stands has wheels that do not slip
  const Vec2 slip(noise_.odometry_sigma * normal(id, step, kOdometry, 0),
                  noise_.odometry_sigma * normal(id, step, kOdometry, 1));
  o.position += rotated(body + n * slip, o.heading);
  o.heading = wrap_angle(o.heading + wrap_angle(after.heading - before.heading) +
                         n * noise_.heading_sigma * normal(id, step, kOdometry, 2));
}

void RelativeSensing::note_starts(const std::vector<Vec2>& starts) {
  std::size_t pairs = 0;
  for (std::size_t i = 0; i < starts.size(); ++i) {
    for (std::size_t j = 0; j < starts.size(); ++j) {
      if (i != j && (starts[i] - starts[j]).norm() <= range_) ++pairs;
    }
  }
  start_ranged_mean_ = starts.empty() ? 0.0 : static_cast<double>(pairs) / static_cast<double>(starts.size());
}

void RelativeSensing::record_estimate(Step step, const Pose2& estimate, const Pose2& truth) {
  const double error = (estimate.position - truth.position).norm();
  const double heading = std::abs(wrap_angle(estimate.heading - truth.heading)) * kDegPerRad;
  if (step == 0) {
    start_errors_.push_back(error);
    start_heading_error_max_ = std::max(start_heading_error_max_, heading);
  } else {
    run_errors_.push_back(error);
    run_heading_errors_.push_back(heading);
  }
}

PoseErrorSummary RelativeSensing::summary() const {
  PoseErrorSummary s;
  s.start_p50_m = percentile(start_errors_, 0.5);
  s.start_max_m = start_errors_.empty() ? 0.0 : *std::max_element(start_errors_.begin(), start_errors_.end());
  s.start_heading_max_deg = start_heading_error_max_;
  s.start_ranged_mean = start_ranged_mean_;
  s.run_p50_m = percentile(run_errors_, 0.5);
  s.run_p95_m = percentile(run_errors_, 0.95);
  s.run_max_m = run_errors_.empty() ? 0.0 : *std::max_element(run_errors_.begin(), run_errors_.end());
  s.run_heading_p95_deg = percentile(run_heading_errors_, 0.95);
  s.samples = static_cast<std::int64_t>(start_errors_.size() + run_errors_.size());
  return s;
}

}  // namespace swarm
