#include "common/grid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace swarm {
namespace {
/// Number of cells along a side: those whose centre (i + 0.5) L lies inside [0, extent].
int cells_along(double extent, double length) {
  return static_cast<int>(std::floor(extent / length + 0.5));
}
}  // namespace

Grid::Grid(const FieldSpec& field, double cell_length)
    : field_(field), length_(cell_length),
      cols_(cells_along(field.width, cell_length)), rows_(cells_along(field.height, cell_length)) {
  if (!(field.width > 0.0) || !(field.height > 0.0) || !(cell_length > 0.0)) {
    throw std::invalid_argument("grid: field size and cell length must be positive");
  }
  if (cols_ < 1 || rows_ < 1) {
    throw std::invalid_argument("grid: the field is smaller than half a grid cell");
  }
}

int Grid::col_at(double x) const {
  return std::clamp(static_cast<int>(std::floor(x / length_)), 0, cols_ - 1);
}

int Grid::row_at(double y) const {
  return std::clamp(static_cast<int>(std::floor(y / length_)), 0, rows_ - 1);
}

std::optional<CellIndex> Grid::cell_at(const Vec2& p) const {
  if (!(p.x() >= 0.0 && p.y() >= 0.0 && p.x() <= field_.width && p.y() <= field_.height)) {
    return std::nullopt;
  }
  return index(col_at(p.x()), row_at(p.y()));
}

}  // namespace swarm
