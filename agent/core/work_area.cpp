#include "agent/core/work_area.hpp"

#include <algorithm>
#include <iterator>
#include <limits>
#include <utility>

#include "common/cell_owners.hpp"

namespace swarm {

WorkArea::WorkArea(const Grid& grid, RobotId self, std::size_t robots)
    : grid_(grid), self_(self), robots_(robots), blocked_(grid.cell_count(), 0) {}

void WorkArea::sweep_by_lanes(const Lanes& lanes) {
  layout_ = LaneLayout{};
  if (!lanes.enabled()) return;
  layout_.lane_of_row.assign(static_cast<std::size_t>(grid_.rows()), 0);
  for (int lane = 0; lane < lanes.count(); ++lane) {
    layout_.rows.push_back(lanes.rows(lane));
    for (int row = lanes.rows(lane).first; row <= lanes.rows(lane).second; ++row) layout_.lane_of_row[row] = lane;
  }
}

void WorkArea::partition(const std::vector<Vec2>& sites, const CoverageReplica& coverage, const BalanceCosts* balance) {
  if (balance) {
    // At the start every cell is still to cover: the partition of the whole grid.
    balance_ = *balance;
    std::vector<CellIndex> all(grid_.cell_count());
    for (CellIndex c = 0; c < static_cast<CellIndex>(all.size()); ++c) all[c] = c;
    const BalancedPartition balanced = balance_partition(balance_problem(all, {sites.begin(), sites.end()}), *balance);
    owner_.assign(balanced.owner.begin(), balanced.owner.end());
  } else {
    owner_ = nearest_site_of_cells(grid_, sites);
  }
  sites_ = sites;
  own_cell_.assign(owner_.size(), 0);
  for (std::size_t c = 0; c < owner_.size(); ++c) own_cell_[c] = owner_[c] == self_ ? 1 : 0;
  plan_sweep(sites_[self_], coverage);
  count_work(coverage);
  // No assignment yet: the own cell, whatever the sharing.
  work_in(self_, {}, coverage, false);
}

void WorkArea::restore(const std::vector<RobotId>& owner, const std::vector<Vec2>& sites,
                       const std::vector<CellIndex>& blocked, const std::vector<int>& works_in,
                       const CoverageReplica& coverage) {
  sites_ = sites;
  owner_ = owner;
  cell_mask_owner_ = -2;  // rebuilt by the next work_in()
  own_cell_.assign(owner_.size(), 0);
  for (std::size_t c = 0; c < owner_.size(); ++c) own_cell_[c] = owner_[c] == self_ ? 1 : 0;
  assignment_.works_in = works_in;
  // The obstacle map regroups the hits at the next exchange; until then the sender's
  // blocked cells hold.
  blocked_cells_ = blocked;
  for (CellIndex c : blocked_cells_) {
    blocked_[c] = 1;
    if (!coverage.covered(c)) ++blocked_uncovered_;
  }
  plan_sweep(sites_[self_], coverage);
  count_work(coverage);
}

void WorkArea::count_newly_covered(CellIndex c) {
  if (!owner_.empty()) {
    CellWork& w = cell_work_[owner_[c]];
    --w.remaining;
    uncovered_sum_[owner_[c]] -= grid_.centre(c);
  }
  if (!own_cell_.empty() && own_cell_[c]) {
    --own_uncovered_;
    if (!run_of_cell_.empty() && run_of_cell_[c] >= 0) --run_left_[run_of_cell_[c]];
  }
  if (!work_mask_.empty() && work_mask_[c]) --work_uncovered_;
}

void WorkArea::count_newly_open(CellIndex c) {
  if (!owner_.empty()) {
    CellWork& w = cell_work_[owner_[c]];
    ++w.remaining;
    uncovered_sum_[owner_[c]] += grid_.centre(c);
  }
  if (!own_cell_.empty() && own_cell_[c]) {
    ++own_uncovered_;
    if (!run_of_cell_.empty() && run_of_cell_[c] >= 0) ++run_left_[run_of_cell_[c]];
  }
  if (!work_mask_.empty() && work_mask_[c]) ++work_uncovered_;
}

void WorkArea::note_covered(CellIndex c) {
  if (blocked_[c]) {
    --blocked_uncovered_;  // it counted as done already
  } else {
    count_newly_covered(c);
  }
}

void WorkArea::set_blocked(const std::vector<CellIndex>& cells, const CoverageReplica& coverage) {
  std::vector<CellIndex> gone, added;
  std::set_difference(blocked_cells_.begin(), blocked_cells_.end(), cells.begin(), cells.end(),
                      std::back_inserter(gone));
  std::set_difference(cells.begin(), cells.end(), blocked_cells_.begin(), blocked_cells_.end(),
                      std::back_inserter(added));
  blocked_cells_ = cells;
  for (CellIndex c : added) {
    blocked_[c] = 1;
    if (coverage.covered(c)) continue;
    ++blocked_uncovered_;
    count_newly_covered(c);
  }
  for (CellIndex c : gone) {
    blocked_[c] = 0;
    if (coverage.covered(c)) continue;
    --blocked_uncovered_;
    count_newly_open(c);
  }
}

void WorkArea::take_owners(const std::vector<std::optional<Vec2>>& positions, const CoverageReplica& coverage) {
  for (std::size_t c = 0; c < owner_.size(); ++c) own_cell_[c] = owner_[c] == self_ ? 1 : 0;
  plan_sweep(self_ < positions.size() && positions[self_] ? *positions[self_] : sites_[self_], coverage);
  count_work(coverage);
  cell_mask_owner_ = -2;  // rebuild the mask of the cell worked in (work_in, next)
}

BalanceProblem WorkArea::balance_problem(const std::vector<CellIndex>& cells,
                                         const std::vector<std::optional<Vec2>>& starts) const {
  BalanceProblem problem;
  problem.cells.reserve(cells.size());
  for (CellIndex c : cells) {
    problem.cells.push_back(grid_.centre(c));
    if (!layout_.rows.empty()) problem.bands.push_back(layout_.lane_of_row[grid_.row_of(c)]);
  }
  problem.starts = starts;
  return problem;
}

void WorkArea::plan_sweep(const Vec2& from, const CoverageReplica& coverage) {
  runs_.clear();
  run_of_cell_.clear();
  if (layout_.rows.empty()) return;
  std::vector<std::uint8_t> open(own_cell_.size(), 0);
  for (std::size_t c = 0; c < own_cell_.size(); ++c) {
    open[c] = own_cell_[c] && !done(static_cast<CellIndex>(c), coverage) ? 1 : 0;
  }
  runs_ = plan_lane_runs(grid_, layout_, open, from);
  run_of_cell_.assign(own_cell_.size(), -1);
  for (std::size_t r = 0; r < runs_.size(); ++r) {
    const LaneRun& run = runs_[r];
    for (int row = layout_.rows[run.lane].first; row <= layout_.rows[run.lane].second; ++row) {
      for (int col = run.first_col; col <= run.last_col; ++col) {
        const CellIndex c = grid_.index(col, row);
        if (own_cell_[c]) run_of_cell_[c] = static_cast<int>(r);
      }
    }
  }
}

std::optional<LaneRun> WorkArea::sweep_run() const {
  if (!sweeping_own_) return std::nullopt;
  for (std::size_t r = 0; r < runs_.size(); ++r) {
    if (run_left_[r] > 0) return runs_[r];
  }
  return std::nullopt;
}

void WorkArea::count_work(const CoverageReplica& coverage) {
  own_uncovered_ = 0;
  cell_work_.assign(robots_, CellWork{});
  uncovered_sum_.assign(cell_work_.size(), Vec2(0.0, 0.0));
  run_left_.assign(runs_.size(), 0);
  for (std::size_t c = 0; c < owner_.size(); ++c) {
    if (done(static_cast<CellIndex>(c), coverage)) continue;
    if (own_cell_[c]) {
      ++own_uncovered_;
      if (!run_of_cell_.empty() && run_of_cell_[c] >= 0) ++run_left_[run_of_cell_[c]];
    }
    ++cell_work_[owner_[c]].remaining;
    uncovered_sum_[owner_[c]] += grid_.centre(static_cast<CellIndex>(c));
  }
}

void WorkArea::work_in(int owner, const std::vector<std::optional<Vec2>>& positions, const CoverageReplica& coverage,
                       bool share_work) {
  works_in_ = owner;
  if (owner == self_ && (assignment_.works_in.empty() || !share_work)) {
    work_mask_ = own_cell_;
    work_cells_.reset();
    work_uncovered_ = own_uncovered_;
    sweeping_own_ = true;
    return;
  }
  sweeping_own_ = false;
  // Cleared cell by cell where the last share's cells are known: a helper re-splits its
  // cell at every exchange, and a pass over the whole grid then cost more than its step.
  if (work_cells_ && work_mask_.size() == owner_.size()) {
    for (CellIndex c : *work_cells_) work_mask_[c] = 0;
  } else {
    work_mask_.assign(owner_.size(), 0);
  }
  work_cells_.emplace();
  work_uncovered_ = 0;
  if (owner != cell_mask_owner_) {
    cell_mask_owner_ = owner;
    cell_mask_.assign(owner_.size(), 0);
    cells_of_mask_owner_.clear();
    for (std::size_t c = 0; c < owner_.size(); ++c) {
      if (static_cast<int>(owner_[c]) != owner) continue;
      cell_mask_[c] = 1;
      cells_of_mask_owner_.push_back(static_cast<CellIndex>(c));
    }
  }
  if (owner < 0) return;
  // The robots working this Voronoi cell split its uncovered grid cells by nearness, so
  // an owner and its helpers do not sweep the same part (ties: lowest id).
  std::vector<std::pair<RobotId, Vec2>> workers;
  for (std::size_t i = 0; i < assignment_.works_in.size(); ++i) {
    if (assignment_.works_in[i] == owner && positions[i]) workers.emplace_back(static_cast<RobotId>(i), *positions[i]);
  }
  sweeping_own_ = owner == self_ && workers.size() <= 1;
  for (CellIndex c : cells_of_mask_owner_) {
    if (done(c, coverage)) continue;
    const Vec2 centre = grid_.centre(c);
    RobotId nearest = self_;
    double best = std::numeric_limits<double>::infinity();
    for (const auto& [id, p] : workers) {
      const double d = (p - centre).squaredNorm();
      if (d < best) {
        best = d;
        nearest = id;
      }
    }
    if (nearest == self_) {
      work_mask_[c] = 1;
      work_cells_->push_back(c);
      ++work_uncovered_;
    }
  }
}

void WorkArea::rebalance(const std::vector<std::optional<Vec2>>& positions, const HelpCosts& costs,
                         const std::vector<bool>& busy, const CoverageReplica& coverage, bool share_work) {
  if (!to_balance_.empty()) balance_handed_over(positions, busy, coverage, share_work);
  for (std::size_t j = 0; j < cell_work_.size(); ++j) {
    CellWork& w = cell_work_[j];
    w.centroid = w.remaining > 0 ? Vec2(uncovered_sum_[j] / static_cast<double>(w.remaining)) : Vec2(0.0, 0.0);
  }
  assignment_ = assign_help(cell_work_, positions, costs, assignment_, busy);
  if (!share_work) return;
  const int target = assignment_.works_in[self_];
  int workers = 0;
  for (int w : assignment_.works_in) workers += target >= 0 && w == target ? 1 : 0;
  // Re-split whenever the cell is shared (the workers move); keep the mask otherwise.
  if (target != works_in_ || workers > 1 || shared_last_) work_in(target, positions, coverage, share_work);
  shared_last_ = workers > 1;
}

void WorkArea::hand_over(RobotId dead, const std::vector<bool>& retired,
                         const std::vector<std::optional<Vec2>>& positions, const CoverageReplica& coverage,
                         bool share_work) {
  if (owner_.empty()) return;
  // Every agent holds the same sites and the same retired robots at this step: the same
  // new owners. The replicas and positions agree only at exchange steps, so a balanced
  // partition balances the dead robot's cells at the next (rebalance()).
  if (balance_) {
    for (CellIndex c = 0; c < static_cast<CellIndex>(owner_.size()); ++c) {
      if (owner_[c] == dead) to_balance_.push_back(c);
    }
  }
  if (!hand_over_cells(owner_, grid_, sites_, dead, retired)) return;
  take_owners(positions, coverage);
  work_in(works_in_ == static_cast<int>(dead) ? self_ : works_in_, positions, coverage, share_work);
}

void WorkArea::balance_handed_over(const std::vector<std::optional<Vec2>>& positions, const std::vector<bool>& busy,
                                   const CoverageReplica& coverage, bool share_work) {
  std::vector<CellIndex> open;  // the cells handed over and still to cover
  std::sort(to_balance_.begin(), to_balance_.end());
  to_balance_.erase(std::unique(to_balance_.begin(), to_balance_.end()), to_balance_.end());
  for (CellIndex c : to_balance_) {
    if (!done(c, coverage)) open.push_back(c);
  }
  to_balance_.clear();
  if (open.empty()) return;
  std::vector<std::optional<Vec2>> starts(robots_);
  for (std::size_t i = 0; i < robots_; ++i) {
    if (i < positions.size() && positions[i] && !(i < busy.size() && busy[i])) starts[i] = positions[i];
  }
  BalanceProblem problem = balance_problem(open, starts);
  problem.base_steps.assign(robots_, 0.0);
  std::vector<int> held(robots_, 0);  // each robot's uncovered cells outside `open`
  for (std::size_t i = 0; i < robots_; ++i) held[i] = cell_work_[i].remaining;
  for (CellIndex c : open) --held[owner_[c]];
  for (std::size_t i = 0; i < robots_; ++i) {
    problem.base_steps[i] = static_cast<double>(held[i]) / balance_->cells_per_step;
  }
  const BalancedPartition balanced = balance_partition(problem, *balance_);
  for (std::size_t k = 0; k < open.size(); ++k) {
    // -1: no robot free to take it; the nearest start's, as handed over.
    if (balanced.owner[k] >= 0) owner_[open[k]] = static_cast<RobotId>(balanced.owner[k]);
  }
  take_owners(positions, coverage);
  work_in(works_in_, positions, coverage, share_work);
}

void WorkArea::balance_by(const BalanceCosts& costs) { balance_ = costs; }

void WorkArea::assign_owners(const std::vector<Vec2>& sites, const std::vector<bool>& excluded,
                             const std::vector<std::optional<Vec2>>& positions, const CoverageReplica& coverage,
                             bool share_work) {
  if (owner_.empty()) return;
  if (std::all_of(excluded.begin(), excluded.end(), [](bool e) { return e; })) return;
  sites_ = sites;
  if (balance_) {
    // Over every cell, whatever is covered: agents that hold the same starts and the
    // same excluded robots compute the same owners, whatever their replicas hold.
    std::vector<std::optional<Vec2>> starts(sites_.size());
    for (std::size_t i = 0; i < sites_.size(); ++i) {
      if (!excluded[i]) starts[i] = sites_[i];
    }
    std::vector<CellIndex> all(owner_.size());
    for (CellIndex c = 0; c < static_cast<CellIndex>(all.size()); ++c) all[c] = c;
    const BalancedPartition balanced = balance_partition(balance_problem(all, starts), *balance_);
    for (std::size_t c = 0; c < owner_.size(); ++c) owner_[c] = static_cast<RobotId>(balanced.owner[c]);
  } else {
    for (std::size_t c = 0; c < owner_.size(); ++c) {
      owner_[c] = *nearest_site(sites_, grid_.centre(static_cast<CellIndex>(c)), &excluded);
    }
  }
  take_owners(positions, coverage);
  const bool owner_gone = works_in_ < 0 || static_cast<std::size_t>(works_in_) >= excluded.size() ||
                          excluded[static_cast<std::size_t>(works_in_)];
  work_in(owner_gone ? self_ : works_in_, positions, coverage, share_work);
}

SearchArea WorkArea::search_area(bool share_work, bool roam_when_done) const {
  if (work_uncovered_ == 0 && works_in_ >= 0 && cell_mask_owner_ == works_in_ && cell_work_[works_in_].remaining > 0) {
    // Its share of a split cell is done before the next exchange: help with the rest.
    return SearchArea{
        &cell_mask_, cell_work_[works_in_].remaining, false, roam_when_done, &blocked_, blocked_uncovered_,
        std::nullopt};
  }
  SearchArea area{&work_mask_, work_uncovered_,    !share_work, roam_when_done,
                  &blocked_,   blocked_uncovered_, std::nullopt};
  area.first_run = sweep_run();
  return area;
}

}  // namespace swarm
