#include "agent/core/lanes.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "common/disk_sweep.hpp"

namespace swarm {

Lanes::Lanes(const Grid& grid, double width_r, double range) : grid_(&grid) {
  if (!(width_r >= 0.0) || width_r > 2.0) {
    throw std::invalid_argument("lanes: lane_width_r must be in [0, 2], got " + std::to_string(width_r));
  }
  if (width_r == 0.0) return;
  const double h = grid.field().height;
  count_ = std::max(1, static_cast<int>(std::ceil(h / (width_r * range))));
  height_ = h / count_;
  tolerance_ = std::max(0.0, range - 0.5 * height_);
}

int Lanes::lane_of(CellIndex cell) const {
  if (!enabled()) return 0;
  const int lane = static_cast<int>(std::floor(grid_->centre(cell).y() / height_));
  return std::clamp(lane, 0, count_ - 1);
}

Vec2 Lanes::aim(CellIndex cell) const {
  const Vec2 c = grid_->centre(cell);
  if (!enabled()) return c;
  return {c.x(), line(lane_of(cell))};
}

bool Lanes::on_lane(const Vec2& p, CellIndex cell) const {
  return !enabled() || std::abs(p.y() - line(lane_of(cell))) <= tolerance_;
}

bool Lanes::near_line(const Vec2& p, CellIndex cell, double distance) const {
  return !enabled() || std::abs(p.y() - line(lane_of(cell))) <= distance;
}

std::pair<int, int> Lanes::rows(int lane) const {
  const double l = grid_->cell_length();
  // Row r's centre (r + 1/2) L lies in [lane h, (lane + 1) h).
  const int first = std::max(0, static_cast<int>(std::ceil(lane * height_ / l - 0.5)));
  int last = std::min(grid_->rows() - 1, static_cast<int>(std::ceil((lane + 1) * height_ / l - 0.5)) - 1);
  if (lane == count_ - 1) last = grid_->rows() - 1;
  return {first, last};
}

const std::vector<CellIndex>& LaneSweep::place(const Vec2& p) {
  counted_inside_.clear();
  visits_.clear();
  sample(p);
  return visits_;
}

void LaneSweep::sample(const Vec2& p) {
  scratch_.clear();
  cells_in_disk(*grid_, p, radius_, scratch_);
  next_.clear();
  for (CellIndex c : scratch_) {
    if (std::binary_search(counted_inside_.begin(), counted_inside_.end(), c)) {
      next_.push_back(c);
    } else if (lanes_->on_lane(p, c)) {
      visits_.push_back(c);
      next_.push_back(c);
    }
  }
  counted_inside_.swap(next_);  // scratch_ is sorted, so next_ is too
}

const std::vector<CellIndex>& LaneSweep::move(const Vec2& from, const Vec2& to) {
  visits_.clear();
  const double length = (to - from).norm();
  // The world's samples (common/disk_sweep.hpp): a centre counted here is one the world
  // counts too, never one between its samples.
  const int samples = std::max(1, static_cast<int>(std::ceil(length / (0.5 * radius_))));
  for (int k = 1; k <= samples; ++k) sample(from + (to - from) * (static_cast<double>(k) / samples));
  return visits_;
}

}  // namespace swarm
