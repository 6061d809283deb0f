#include "agent/core/obstacle_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace swarm {
namespace {

constexpr std::int64_t kSpan = HitRaster::kSpan;

double cross(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

/// Andrew's monotone chain: the convex hull, counter-clockwise, without collinear points.
std::vector<Vec2> convex_hull(std::vector<Vec2> points) {
  std::sort(points.begin(), points.end(),
            [](const Vec2& a, const Vec2& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  if (points.size() < 3) return points;
  std::vector<Vec2> hull(2 * points.size());
  std::size_t k = 0;
  for (const Vec2& p : points) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p) <= 0.0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], points[i]) <= 0.0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);
  return hull;
}

/// Distance (m) of `p` inside a counter-clockwise convex polygon (negative outside).
double depth_inside(const std::vector<Vec2>& hull, const Vec2& p) {
  double depth = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Vec2& a = hull[i];
    const Vec2& b = hull[(i + 1) % hull.size()];
    const double length = (b - a).norm();
    if (length < 1e-12) continue;
    depth = std::min(depth, cross(a, b, p) / length);
  }
  return depth;
}

}  // namespace

ObstacleMap::ObstacleMap(const Grid& grid, int rays, double range, double margin)
    : grid_(&grid), raster_(raster_of(grid)), rays_(rays), range_(range), margin_(margin), quantum_(raster_.quantum()),
      blocked_(static_cast<std::size_t>(grid.cell_count()), 0) {
  if (rays < 1 || !(range > 0.0) || !(margin >= 0.0)) {
    throw std::invalid_argument("obstacle map: need rays >= 1, range > 0 and margin >= 0");
  }
}

void ObstacleMap::mark_free(const Vec2& from, const Vec2& dir, double length) {
  // Up to one raster step short of a hit: the hit's own raster point stays possible.
  for (double t = 0.0; t < length - quantum_; t += 0.5 * quantum_) {
    const Key k = key_of(from + t * dir);
    if (!free_.insert(k).second) continue;
    const auto [first, last] = probes_.equal_range(k);
    for (auto it = first; it != last; ++it) {
      if (hits_.erase(it->second) > 0) dirty_ = true;
    }
    probes_.erase(k);
  }
}

bool ObstacleMap::observe(const Pose2& pose, const std::vector<ObstacleReading>& readings) {
  for (int k = 0; k < rays_; ++k) {
    double bearing = 2.0 * std::numbers::pi * k / rays_;
    if (bearing > std::numbers::pi) bearing -= 2.0 * std::numbers::pi;
    const double angle = pose.heading + bearing;
    const Vec2 dir(std::cos(angle), std::sin(angle));
    const auto hit = std::find_if(readings.begin(), readings.end(),
                                  [&](const ObstacleReading& r) { return std::abs(r.bearing - bearing) < 1e-9; });
    const double free_length = hit != readings.end() ? hit->range : range_;
    mark_free(pose.position, dir, free_length);
    if (hit == readings.end()) continue;
    // A hit whose probe lies beyond the rays' reach could never be checked: it waits
    // until the robot is nearer.
    if (hit->range + 3.0 * quantum_ > range_ - quantum_) continue;
    const Key key = key_of(pose.position + hit->range * dir);
    const Key probe = key_of(pose.position + (hit->range + 3.0 * quantum_) * dir);
    if (free_.count(probe) || hits_.count(key)) continue;
    hits_.emplace(key, probe);
    probes_.emplace(probe, key);
    dirty_ = true;
  }
  return dirty_;
}

std::vector<ObstacleMap::Key> ObstacleMap::hits() const {
  std::vector<Key> out;
  out.reserve(hits_.size());
  for (const auto& [hit, probe] : hits_) out.push_back(hit);
  std::sort(out.begin(), out.end());
  return out;
}

void ObstacleMap::set_peer_hits(int peer, std::vector<Key> keys) {
  auto& held = peer_hits_[peer];
  if (held == keys) return;
  held = std::move(keys);
  dirty_ = true;
}


bool ObstacleMap::update() {
  if (!dirty_) return false;
  const std::vector<std::uint8_t> before = blocked_;
  rebuild();
  dirty_ = false;
  return blocked_ != before;
}

void ObstacleMap::rebuild() {
  std::fill(blocked_.begin(), blocked_.end(), 0);
  // Groups: hits within L/2 (4 raster steps) of each other.
  constexpr int kLink = 4;
  std::unordered_set<Key> left;
  for (const auto& [hit, probe] : hits_) left.insert(hit);
  for (const auto& [peer, keys] : peer_hits_) left.insert(keys.begin(), keys.end());
  while (!left.empty()) {
    std::vector<Key> group{*left.begin()};
    left.erase(left.begin());
    for (std::size_t i = 0; i < group.size(); ++i) {
      for (int dx = -kLink; dx <= kLink; ++dx) {
        for (int dy = -kLink; dy <= kLink; ++dy) {
          const Key n = group[i] + dx * kSpan + dy;
          if (left.erase(n) > 0) group.push_back(n);
        }
      }
    }
    std::vector<Vec2> points;
    for (Key k : group) points.push_back(point_of(k));
    const std::vector<Vec2> hull = convex_hull(points);
    if (hull.size() < 3) continue;
    Vec2 lo = hull.front(), hi = hull.front();
    for (const Vec2& p : hull) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const int c0 = std::max(0, grid_->col_at(lo.x()) - 1), c1 = std::min(grid_->cols() - 1, grid_->col_at(hi.x()) + 1);
    const int r0 = std::max(0, grid_->row_at(lo.y()) - 1), r1 = std::min(grid_->rows() - 1, grid_->row_at(hi.y()) + 1);
    for (int r = r0; r <= r1; ++r) {
      for (int c = c0; c <= c1; ++c) {
        const CellIndex cell = grid_->index(c, r);
        // A raster point stands for a square of side q around it: the true boundary point
        // may lie q / sqrt(2) farther out, so that much is added to the margin.
        if (depth_inside(hull, grid_->centre(cell)) > margin_ + quantum_ * std::numbers::sqrt2 / 2.0) blocked_[cell] = 1;
      }
    }
  }
}

std::vector<CellIndex> ObstacleMap::blocked_cells() const {
  std::vector<CellIndex> out;
  for (std::size_t c = 0; c < blocked_.size(); ++c) {
    if (blocked_[c]) out.push_back(static_cast<CellIndex>(c));
  }
  return out;
}

}  // namespace swarm
