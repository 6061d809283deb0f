#include "common/disk_sweep.hpp"

#include <algorithm>
#include <cmath>

namespace swarm {

void cells_in_disk(const Grid& grid, const Vec2& p, double radius, std::vector<CellIndex>& out) {
  const double l = grid.cell_length();
  const int c0 = std::max(0, static_cast<int>(std::ceil((p.x() - radius) / l - 0.5)));
  const int c1 = std::min(grid.cols() - 1, static_cast<int>(std::floor((p.x() + radius) / l - 0.5)));
  const int r0 = std::max(0, static_cast<int>(std::ceil((p.y() - radius) / l - 0.5)));
  const int r1 = std::min(grid.rows() - 1, static_cast<int>(std::floor((p.y() + radius) / l - 0.5)));
  const double r2 = radius * radius;
  for (int row = r0; row <= r1; ++row) {
    for (int col = c0; col <= c1; ++col) {
      if ((grid.centre(col, row) - p).squaredNorm() <= r2) out.push_back(grid.index(col, row));
    }
  }
}

const std::vector<CellIndex>& DiskSweep::place(const Vec2& p) {
  inside_.clear();
  visits_.clear();
  cells_in_disk(*grid_, p, radius_, inside_);
  visits_ = inside_;
  return visits_;
}

void DiskSweep::sample(const Vec2& p) {
  scratch_.clear();
  cells_in_disk(*grid_, p, radius_, scratch_);
  for (CellIndex c : scratch_) {
    if (!std::binary_search(inside_.begin(), inside_.end(), c)) visits_.push_back(c);
  }
  inside_.swap(scratch_);
}

const std::vector<CellIndex>& DiskSweep::move(const Vec2& from, const Vec2& to) {
  visits_.clear();
  const double length = (to - from).norm();
  const int samples = std::max(1, static_cast<int>(std::ceil(length / (kSweepSampleShare * radius_))));
  for (int k = 1; k <= samples; ++k) {
    sample(from + (to - from) * (static_cast<double>(k) / samples));
  }
  return visits_;
}

}  // namespace swarm
