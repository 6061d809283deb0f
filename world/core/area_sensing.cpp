#include "world/core/area_sensing.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace swarm {

AreaSensing::AreaSensing(const FieldSpec& field, double spacing, double radius) : spacing_(spacing), radius_(radius) {
  if (!(spacing > 0.0) || !(radius > 0.0)) throw std::invalid_argument("area sensing: spacing and radius must be positive");
  cols_ = static_cast<int>(std::floor(field.width / spacing - 0.5)) + 1;
  rows_ = static_cast<int>(std::floor(field.height / spacing - 0.5)) + 1;
  cols_ = std::max(cols_, 0);
  rows_ = std::max(rows_, 0);
  sensed_.assign(static_cast<std::size_t>(cols_) * static_cast<std::size_t>(rows_), 0);
}

// An excluded point is stored as sensed (2) so that sweeps skip it; it is in neither count.
void AreaSensing::exclude(const Shape& shape) {
  // Only the raster points of the shape's bounding box can lie inside it.
  Vec2 lo = shape.centre - Vec2(shape.radius, shape.radius);
  Vec2 hi = shape.centre + Vec2(shape.radius, shape.radius);
  for (const Vec2& v : shape.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const int i0 = std::max(0, static_cast<int>(std::ceil(lo.x() / spacing_ - 0.5)));
  const int i1 = std::min(cols_ - 1, static_cast<int>(std::floor(hi.x() / spacing_ - 0.5)));
  const int j0 = std::max(0, static_cast<int>(std::ceil(lo.y() / spacing_ - 0.5)));
  const int j1 = std::min(rows_ - 1, static_cast<int>(std::floor(hi.y() / spacing_ - 0.5)));
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) {
      std::uint8_t& point = sensed_[static_cast<std::size_t>(j) * static_cast<std::size_t>(cols_) + static_cast<std::size_t>(i)];
      if (point == 2 || !contains(shape, Vec2((i + 0.5) * spacing_, (j + 0.5) * spacing_))) continue;
      if (point == 1) --sensed_count_;
      point = 2;
      ++excluded_;
    }
  }
}

void AreaSensing::sweep(const Vec2& from, const Vec2& to) {
  const double r2 = radius_ * radius_;
  // Raster indices of the capsule's bounding box: point i sits at (i + 1/2) spacing.
  auto first = [&](double v) { return std::max(0, static_cast<int>(std::ceil((v - radius_) / spacing_ - 0.5))); };
  auto last = [&](double v, int n) { return std::min(n - 1, static_cast<int>(std::floor((v + radius_) / spacing_ - 0.5))); };
  const int i0 = first(std::min(from.x(), to.x()));
  const int i1 = last(std::max(from.x(), to.x()), cols_);
  const int j0 = first(std::min(from.y(), to.y()));
  const int j1 = last(std::max(from.y(), to.y()), rows_);
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * static_cast<std::size_t>(cols_) + static_cast<std::size_t>(i);
      if (sensed_[k]) continue;
      const Vec2 p((i + 0.5) * spacing_, (j + 0.5) * spacing_);
      if (squared_distance_to_segment(p, from, to) <= r2) {
        sensed_[k] = 1;
        ++sensed_count_;
      }
    }
  }
}

std::vector<Vec2> AreaSensing::unsensed(std::size_t max) const {
  std::vector<Vec2> out;
  for (int j = 0; j < rows_ && out.size() < max; ++j) {
    for (int i = 0; i < cols_ && out.size() < max; ++i) {
      if (!sensed_[static_cast<std::size_t>(j) * static_cast<std::size_t>(cols_) + static_cast<std::size_t>(i)]) {
        out.emplace_back((i + 0.5) * spacing_, (j + 0.5) * spacing_);
      }
    }
  }
  return out;
}

double AreaSensing::sensed_pct() const {
  return points() <= 0 ? 100.0 : 100.0 * static_cast<double>(sensed_count_) / static_cast<double>(points());
}

}  // namespace swarm
