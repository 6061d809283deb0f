#include "world/core/coverage_metrics.hpp"

#include <stdexcept>

namespace swarm {

CoverageMetrics::CoverageMetrics(const Grid& grid)
    : free_(static_cast<std::size_t>(grid.cell_count()), 1), visits_(static_cast<std::size_t>(grid.cell_count()), 0),
      free_cells_(grid.cell_count()) {}

void CoverageMetrics::block(CellIndex cell) {
  if (cell >= free_.size()) throw std::out_of_range("coverage metrics: cell out of range");
  if (total_visits_ > 0) throw std::logic_error("coverage metrics: block cells before counting visits");
  if (free_[cell]) --free_cells_;
  free_[cell] = 0;
}

void CoverageMetrics::add_visits(const std::vector<CellIndex>& cells) {
  for (CellIndex c : cells) {
    if (c >= visits_.size()) throw std::out_of_range("coverage metrics: cell out of range");
    if (!free_[c]) continue;
    if (visits_[c]++ == 0) ++covered_cells_;
    ++total_visits_;
    open_step_visits_.push_back(c);
  }
}

void CoverageMetrics::end_step(Step step) {
  if (!full_step_ && full()) full_step_ = step;
  last_step_visits_.swap(open_step_visits_);
  open_step_visits_.clear();
}

double CoverageMetrics::recovered_rate_pct() const {
  if (free_cells_ == 0) return 0.0;
  int twice = 0;
  for (std::size_t c = 0; c < visits_.size(); ++c) {
    if (free_[c] && visits_[c] >= 2) ++twice;
  }
  return 100.0 * twice / free_cells_;
}

double CoverageMetrics::redundancy() const {
  if (free_cells_ == 0) return 0.0;
  return (static_cast<double>(total_visits_) - free_cells_) / free_cells_;
}

int CoverageMetrics::one_cell_per_step_ref(int robots) const {
  if (robots <= 0) throw std::invalid_argument("coverage metrics: robots must be positive");
  return (free_cells_ + robots - 1) / robots;
}

RunSummary coverage_summary(const MissionConfig& mission, int robots, const CoverageMetrics& metrics,
                            double area_sensed_pct) {
  RunSummary s;
  s.scenario = mission.name;
  s.controller = mission.controller.name;
  s.robots = robots;
  s.seed = mission.seed;
  s.free_cells = metrics.free_cells();
  s.covered_cells = metrics.covered_cells();
  s.coverage_pct = s.free_cells ? 100.0 * s.covered_cells / s.free_cells : 100.0;
  s.recovered_rate_pct = metrics.recovered_rate_pct();
  s.redundancy = metrics.redundancy();
  s.area_sensed_pct = area_sensed_pct;
  s.one_cell_per_step_ref = metrics.one_cell_per_step_ref(s.robots);
  if (auto full = metrics.steps_to_full_coverage()) {
    s.steps_to_full_coverage = *full;
    s.efficiency = *full > 0 ? static_cast<double>(s.one_cell_per_step_ref) / *full : 1.0;
  }
  s.full_coverage = metrics.full();
  return s;
}

}  // namespace swarm
