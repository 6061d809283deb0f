#include "agent/core/obstacle_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace swarm {
namespace {

constexpr std::int64_t kSpan = HitRaster::kSpan;
/// Hits within this many raster steps (L/2) of each other belong to one obstacle and
/// give the boundary's direction.
constexpr int kLink = 4;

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

bool ObstacleMap::observe(const Pose2& pose, const std::vector<ObstacleReading>& readings, Step step) {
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
    const Key point = key_of(pose.position + hit->range * dir);
    const Key probe = key_of(pose.position + (hit->range + 3.0 * quantum_) * dir);
    if (const auto known = hits_.find(point); known != hits_.end()) {
      known->second.seen = step;
      continue;
    }
    if (free_.count(probe)) continue;
    hits_.emplace(point, Hit{probe, HitRaster::hit_key(point, angle + std::numbers::pi), step});
    probes_.emplace(probe, point);
    dirty_ = true;
  }
  if (hit_lifetime_ > 0) drop_expired(step);
  return dirty_;
}

void ObstacleMap::drop_expired(Step step) {
  for (auto it = hits_.begin(); it != hits_.end();) {
    if (step - it->second.seen <= hit_lifetime_) {
      ++it;
      continue;
    }
    const auto [first, last] = probes_.equal_range(it->second.probe);
    for (auto p = first; p != last; ++p) {
      if (p->second == it->first) {
        probes_.erase(p);
        break;
      }
    }
    it = hits_.erase(it);
    dirty_ = true;
  }
}

std::vector<ObstacleMap::Key> ObstacleMap::hits() const {
  std::vector<Key> out;
  out.reserve(hits_.size());
  for (const auto& [point, hit] : hits_) out.push_back(hit.key);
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
  // Raster point -> hit key, the own hits first (a peer's hit at the same point is the
  // same boundary point).
  std::unordered_map<Key, Key> all;
  for (const auto& [point, hit] : hits_) all.emplace(point, hit.key);
  for (const auto& [peer, keys] : peer_hits_) {
    for (Key k : keys) all.emplace(HitRaster::point_of_hit(k), k);
  }
  // Groups: hits within L/2 (kLink raster steps) of each other.
  std::unordered_set<Key> left;
  for (const auto& [point, key] : all) left.insert(point);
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
    block_group(group, all);
  }
}

void ObstacleMap::block_group(const std::vector<Key>& group, const std::unordered_map<Key, Key>& all) {
  std::vector<Vec2> points;
  points.reserve(group.size());
  for (Key k : group) points.push_back(point_of(k));
  const std::vector<Vec2> hull = convex_hull(points);
  if (hull.size() < 3) return;
  Vec2 lo = hull.front(), hi = hull.front();
  for (const Vec2& p : hull) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const int c0 = std::max(0, grid_->col_at(lo.x()) - 1), c1 = std::min(grid_->cols() - 1, grid_->col_at(hi.x()) + 1);
  const int r0 = std::max(0, grid_->row_at(lo.y()) - 1), r1 = std::min(grid_->rows() - 1, grid_->row_at(hi.y()) + 1);
  const int w = c1 - c0 + 1;
  const int h = r1 - r0 + 1;
  const std::vector<int> nearest = nearest_points(points, c0, r0, w, h);
  std::unordered_map<int, Vec2> normals;  // of the nearest hits, computed once each
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) {
      const CellIndex cell = grid_->index(c, r);
      const Vec2 centre = grid_->centre(cell);
      // A raster point stands for a square of side q around it: the true boundary point
      // may lie q / sqrt(2) farther out, so that much is added to the margin.
      if (depth_inside(hull, centre) <= margin_ + quantum_ * std::numbers::sqrt2 / 2.0) continue;
      const int n = nearest[static_cast<std::size_t>((r - r0) * w + (c - c0))];
      auto it = normals.find(n);
      if (it == normals.end()) it = normals.emplace(n, outward_normal(group[static_cast<std::size_t>(n)], all)).first;
      if ((centre - points[static_cast<std::size_t>(n)]).dot(it->second) < 0.0) blocked_[cell] = 1;
    }
  }
}

std::vector<int> ObstacleMap::nearest_points(const std::vector<Vec2>& points, int c0, int r0, int w, int h) const {
  // Seeds in the cells of the points, then two raster scans that pass each cell's best
  // point on to its neighbours (a distance transform of the labels).
  std::vector<int> nearest(static_cast<std::size_t>(w * h), -1);
  auto centre = [&](int i) { return grid_->centre(c0 + i % w, r0 + i / w); };
  auto offer = [&](int i, int point) {
    if (point < 0) return;
    int& best = nearest[static_cast<std::size_t>(i)];
    const Vec2 p = centre(i);
    if (best < 0 || (points[static_cast<std::size_t>(point)] - p).squaredNorm() <
                        (points[static_cast<std::size_t>(best)] - p).squaredNorm()) {
      best = point;
    }
  };
  for (std::size_t k = 0; k < points.size(); ++k) {
    const int c = std::clamp(grid_->col_at(points[k].x()) - c0, 0, w - 1);
    const int r = std::clamp(grid_->row_at(points[k].y()) - r0, 0, h - 1);
    offer(r * w + c, static_cast<int>(k));
  }
  auto from = [&](int i, int dc, int dr) {
    const int c = i % w + dc;
    const int r = i / w + dr;
    if (c >= 0 && c < w && r >= 0 && r < h) offer(i, nearest[static_cast<std::size_t>(r * w + c)]);
  };
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      for (const auto& [dc, dr] : {std::pair{-1, 0}, std::pair{-1, -1}, std::pair{0, -1}, std::pair{1, -1}}) {
        from(r * w + c, dc, dr);
      }
    }
    for (int c = w - 1; c >= 0; --c) from(r * w + c, 1, 0);
  }
  for (int r = h - 1; r >= 0; --r) {
    for (int c = w - 1; c >= 0; --c) {
      for (const auto& [dc, dr] : {std::pair{1, 0}, std::pair{1, 1}, std::pair{0, 1}, std::pair{-1, 1}}) {
        from(r * w + c, dc, dr);
      }
    }
    for (int c = 0; c < w; ++c) from(r * w + c, -1, 0);
  }
  return nearest;
}

Vec2 ObstacleMap::outward_normal(Key point, const std::unordered_map<Key, Key>& all) const {
  // The boundary's direction: the principal axis of the hits within kLink raster steps;
  // its outside: the side they were seen from.
  std::vector<Vec2> around;
  Vec2 facing(0.0, 0.0);
  for (int dx = -kLink; dx <= kLink; ++dx) {
    for (int dy = -kLink; dy <= kLink; ++dy) {
      const auto it = all.find(point + dx * kSpan + dy);
      if (it == all.end()) continue;
      around.push_back(point_of(it->first));
      facing += HitRaster::facing_of(it->second);
    }
  }
  const Vec2 own_facing = HitRaster::facing_of(all.at(point));
  if (around.size() < 2) return own_facing;
  Vec2 mean(0.0, 0.0);
  for (const Vec2& p : around) mean += p;
  mean /= static_cast<double>(around.size());
  double sxx = 0.0, syy = 0.0, sxy = 0.0;
  for (const Vec2& p : around) {
    const Vec2 d = p - mean;
    sxx += d.x() * d.x();
    syy += d.y() * d.y();
    sxy += d.x() * d.y();
  }
  const double axis = 0.5 * std::atan2(2.0 * sxy, sxx - syy);
  Vec2 normal(-std::sin(axis), std::cos(axis));
  if (facing.squaredNorm() < 1e-12) facing = own_facing;
  return normal.dot(facing) >= 0.0 ? normal : Vec2(-normal);
}

std::vector<CellIndex> ObstacleMap::blocked_cells() const {
  std::vector<CellIndex> out;
  for (std::size_t c = 0; c < blocked_.size(); ++c) {
    if (blocked_[c]) out.push_back(static_cast<CellIndex>(c));
  }
  return out;
}

}  // namespace swarm
