#pragma once
/// Ground-truth coverage bookkeeping and the metrics of docs/spec.md, computed from the true
/// robot paths only.
#include <cstdint>
#include <optional>
#include <vector>

#include "common/grid.hpp"
#include "common/mission.hpp"
#include "common/summary.hpp"
#include "common/types.hpp"

namespace swarm {

class CoverageMetrics {
 public:
  explicit CoverageMetrics(const Grid& grid);

  /// Marks a cell as not free (its centre lies inside a static obstacle): it needs no
  /// visit and is left out of every metric. Call before the first visit is counted.
  void block(CellIndex cell);

  /// Counts one visit of each listed cell (non-free cells are ignored).
  void add_visits(const std::vector<CellIndex>& cells);
  /// Closes step `step`: records it as the full-coverage step if it is the first one.
  void end_step(Step step);

  int free_cells() const { return free_cells_; }
  int covered_cells() const { return covered_cells_; }
  bool full() const { return covered_cells_ == free_cells_; }
  std::optional<Step> steps_to_full_coverage() const { return full_step_; }
  std::uint32_t visits(CellIndex c) const { return visits_[c]; }
  /// The cell needs a visit (its centre lies in no static obstacle).
  bool free(CellIndex c) const { return free_[c] != 0; }
  /// The visits counted in the step last closed by end_step (free cells, once per visit,
  /// in counting order): what a recording stores instead of the whole map.
  const std::vector<CellIndex>& last_step_visits() const { return last_step_visits_; }
  /// Free cells with two or more visits, in % of free cells.
  double recovered_rate_pct() const;
  /// (all visits - free cells) / free cells.
  double redundancy() const;
  /// ceil(free_cells / robots).
  int one_cell_per_step_ref(int robots) const;

 private:
  std::vector<std::uint8_t> free_;
  std::vector<std::uint32_t> visits_;
  int free_cells_ = 0;
  int covered_cells_ = 0;
  std::uint64_t total_visits_ = 0;
  std::optional<Step> full_step_;
  std::vector<CellIndex> open_step_visits_;
  std::vector<CellIndex> last_step_visits_;
};

/// A run's summary with what the mission says (name, controller, seed), `robots` and the
/// coverage metrics of docs/spec.md filled in (`area_sensed_pct`: the area sensed when the
/// field was covered, or now); the driver adds its own counts.
RunSummary coverage_summary(const MissionConfig& mission, int robots, const CoverageMetrics& metrics,
                            double area_sensed_pct);

}  // namespace swarm
