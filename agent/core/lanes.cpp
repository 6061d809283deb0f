#include "agent/core/lanes.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "common/disk_sweep.hpp"

namespace swarm {

/// Row r's centre (r + 1/2) L lies in the band [k h, (k + 1) h) of lane k; h > L, so every
/// band holds one or two rows.
std::vector<Lanes::Span> Lanes::pattern(int rows, double l, double h) {
  std::vector<Span> spans;
  for (int row = 0; row < rows; ++row) {
    const int lane = static_cast<int>(std::floor((row + 0.5) * l / h));
    if (lane >= static_cast<int>(spans.size())) {
      spans.push_back({row, row, (lane + 0.5) * h});
    } else {
      spans.back().last_row = row;
    }
  }
  return spans;
}

/// The top strip must reach the field's top edge H, which lies within L above the top
/// row's centre. Where the pattern's last line is too low, its last lanes become one-row
/// lanes on their rows' centres (L apart, each farther than R from the other rows), the
/// top one raised to H - R (at most 0.3 L above its centre). The repair starts after a
/// one-row lane of the pattern, whose line is within 1.2 L of the next centre, and goes
/// back as far as needed for every step between lines to stay within h.
void Lanes::reach_top(std::vector<Span>& spans, int rows, double l, double h, double top, double range) {
  // A top lane of one row whose pair lies beyond the edge: its line may not leave the
  // field (the row's centre is below H, so the line stays within L/2 of it).
  spans.back().line = std::min(spans.back().line, top);
  if (spans.back().line + range >= top) return;
  for (std::size_t keep = spans.size() - 1; keep > 0; --keep) {
    if (spans[keep - 1].first_row != spans[keep - 1].last_row) continue;
    std::vector<Span> repaired(spans.begin(), spans.begin() + static_cast<std::ptrdiff_t>(keep));
    for (int row = spans[keep].first_row; row < rows; ++row) repaired.push_back({row, row, (row + 0.5) * l});
    repaired.back().line = std::max(repaired.back().line, top - range);
    bool meet = true;
    for (std::size_t k = keep; k < repaired.size(); ++k) meet = meet && repaired[k].line - repaired[k - 1].line <= h;
    if (meet) {
      spans = std::move(repaired);
      return;
    }
  }
}

Lanes::Lanes(const Grid& grid, bool enabled, double range) : grid_(&grid) {
  if (!enabled) return;
  const double l = grid.cell_length();
  if (std::abs(l - std::numbers::sqrt2 * range) > 1e-9 * l) {
    throw std::invalid_argument("lanes: need grid cells of sqrt(2) R, got L = " + std::to_string(l) +
                                " for R = " + std::to_string(range));
  }
  height_ = 4.0 * l / 3.0;
  const int rows = grid.rows();
  spans_ = pattern(rows, l, height_);
  reach_top(spans_, rows, l, height_, grid.field().height, range);
  lane_of_row_.assign(rows, 0);
  for (int lane = 0; lane < count(); ++lane) {
    for (int row = spans_[lane].first_row; row <= spans_[lane].last_row; ++row) lane_of_row_[row] = lane;
  }
  tolerance_ = std::max(0.0, range - 0.5 * height_);
  end_inset_ = 0.5 * ((range - 0.5 * l) + std::sqrt(range * range - 0.25 * height_ * height_));
  const double top = grid.field().height;
  edge_inset_.assign(spans_.size(), 0.0);
  for (std::size_t k = 0; k < spans_.size(); ++k) {
    const double below = k == 0 ? spans_[k].line : 0.5 * (spans_[k].line - spans_[k - 1].line);
    const double above = k + 1 == spans_.size() ? top - spans_[k].line : 0.5 * (spans_[k + 1].line - spans_[k].line);
    const double reach = std::max(below, above);
    edge_inset_[k] = reach < range ? std::min(end_inset_, std::sqrt(range * range - reach * reach)) : 0.0;
  }
}

int Lanes::lane_of(CellIndex cell) const { return enabled() ? lane_of_row_[grid_->row_of(cell)] : 0; }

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

const std::vector<CellIndex>& LaneSweep::place(const Vec2& p) {
  counted_inside_.clear();
  visits_.clear();
  sample(p);
  return visits_;
}

const std::vector<CellIndex>& LaneSweep::jump(const Vec2& p) {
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
  // counts too, never one between its samples. With a smaller radius than the world's the
  // samples must still be the world's, or a centre counted at a sample of ours could lie
  // between two of the world's and out of its reach.
  const int samples = std::max(1, static_cast<int>(std::ceil(length / sample_spacing_)));
  for (int k = 1; k <= samples; ++k) sample(from + (to - from) * (static_cast<double>(k) / samples));
  return visits_;
}

}  // namespace swarm
