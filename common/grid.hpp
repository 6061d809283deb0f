#pragma once
/// The coverage grid of docs/spec.md: square cells of side L = R*sqrt(2) laid from the
/// field's lower-left corner; a partial cell at the far edges counts if its centre lies
/// inside the field.
#include <numbers>
#include <optional>

#include "common/mission.hpp"
#include "common/types.hpp"

namespace swarm {

class Grid {
 public:
  /// @throws std::invalid_argument if the field or the cell length is not positive.
  Grid(const FieldSpec& field, double cell_length);

  int cols() const { return cols_; }
  int rows() const { return rows_; }
  int cell_count() const { return cols_ * rows_; }
  /// Cell side L (m).
  double cell_length() const { return length_; }
  /// The sensing range R = L / sqrt(2) the grid is laid for (m, docs/spec.md).
  double sensing_range() const { return length_ / std::numbers::sqrt2; }
  const FieldSpec& field() const { return field_; }

  CellIndex index(int col, int row) const { return static_cast<CellIndex>(row * cols_ + col); }
  int col_of(CellIndex c) const { return static_cast<int>(c) % cols_; }
  int row_of(CellIndex c) const { return static_cast<int>(c) / cols_; }
  bool contains(int col, int row) const { return col >= 0 && row >= 0 && col < cols_ && row < rows_; }

  /// Centre of a cell (m, mission frame).
  Vec2 centre(CellIndex c) const { return centre(col_of(c), row_of(c)); }
  Vec2 centre(int col, int row) const { return {(col + 0.5) * length_, (row + 0.5) * length_}; }

  /// Column and row of the cell whose square holds p, clamped into the grid.
  int col_at(double x) const;
  int row_at(double y) const;
  /// Cell holding p, or nothing when p is outside the field.
  std::optional<CellIndex> cell_at(const Vec2& p) const;

 private:
  FieldSpec field_;
  double length_;
  int cols_;
  int rows_;
};

}  // namespace swarm
