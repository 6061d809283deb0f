#include "agent/core/balanced_partition.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>

#include "agent/core/lanes.hpp"

namespace swarm {
namespace {

/// The power diagram of the cells, evaluated row by row. Along a row of equal y
/// the power of robot i, (x - s_ix)^2 + k (y - s_iy)^2 - w_i (k: BalanceCosts::
/// y_distance_weight), is x^2 plus the line -2 s_ix x + (s_ix^2 + k (y - s_iy)^2 - w_i),
/// so the owners along the row follow the lower
/// envelope of one line per robot: O(robots) per row and O(1) per cell instead
/// of O(robots) per cell. The finishing times come out of the same pass.
class RowPowerDiagram {
 public:
  /// @param bands per cell, or none; non-decreasing with y one per row
  /// @param base_steps per robot, or none
  RowPowerDiagram(const std::vector<Vec2>& cells, const std::vector<std::optional<Vec2>>& starts,
                  const std::vector<int>* bands, const std::vector<double>* base_steps)
      : cells_(&cells), starts_(&starts), bands_(bands), base_steps_(base_steps) {
    order_.resize(cells.size());
    for (std::size_t c = 0; c < cells.size(); ++c) order_[c] = c;
    std::sort(order_.begin(), order_.end(), [&](std::size_t a, std::size_t b) {
      return cells[a].y() != cells[b].y() ? cells[a].y() < cells[b].y() : cells[a].x() < cells[b].x();
    });
    for (std::size_t k = 0; k < order_.size(); ++k) {
      if (k == 0 || cells[order_[k]].y() != cells[order_[k - 1]].y()) row_begin_.push_back(k);
    }
    row_begin_.push_back(order_.size());
    if (bands_) {
      for (std::size_t k = 1; k < order_.size(); ++k) {
        const std::size_t a = order_[k - 1], b = order_[k];
        const bool same_row = cells[a].y() == cells[b].y();
        if ((same_row && (*bands_)[a] != (*bands_)[b]) || (*bands_)[b] < (*bands_)[a]) {
          throw std::invalid_argument("balance_partition: the bands of cells " + std::to_string(a) + " and " +
                                      std::to_string(b) + " do not grow with y, one per row");
        }
      }
    }
    for (std::size_t i = 0; i < starts.size(); ++i) {
      if (starts[i]) by_x_.push_back(i);
    }
    // Slopes -2 s_x from the highest down; equal slopes by index, the lower kept on ties.
    std::stable_sort(by_x_.begin(), by_x_.end(),
                     [&](std::size_t a, std::size_t b) { return starts[a]->x() < starts[b]->x(); });
  }

  /// Owners (ties: the lower robot index, up to rounding) and finishing times.
  void evaluate(const std::vector<double>& weight, const BalanceCosts& costs, std::vector<int>& owner,
                std::vector<double>& finish) {
    const std::vector<Vec2>& cells = *cells_;
    const std::vector<std::optional<Vec2>>& starts = *starts_;
    owner.assign(cells.size(), -1);
    regions_.assign(starts.size(), Region{});
    for (std::size_t r = 0; r + 1 < row_begin_.size(); ++r) {
      const double y = cells[order_[row_begin_[r]]].y();
      const int band = bands_ ? (*bands_)[order_[row_begin_[r]]] : 0;
      build_envelope(y, weight, costs.y_distance_weight);
      std::size_t at = 0;
      for (std::size_t k = row_begin_[r]; k < row_begin_[r + 1]; ++k) {
        const std::size_t c = order_[k];
        const double x = cells[c].x();
        while (at + 1 < hull_.size()) {
          const double here = hull_[at].value(x), next = hull_[at + 1].value(x);
          if (next < here || (next == here && hull_[at + 1].robot < hull_[at].robot)) {
            ++at;
          } else {
            break;
          }
        }
        const std::size_t i = hull_[at].robot;
        owner[c] = static_cast<int>(i);
        regions_[i].add(band, cells[c], (cells[c] - *starts[i]).squaredNorm());
      }
    }
    finish.assign(starts.size(), 0.0);
    for (std::size_t i = 0; i < starts.size(); ++i) {
      Region& g = regions_[i];
      if (!starts[i] || g.cells == 0) continue;
      g.close_band();
      // With bands: to the nearer end of the first or the last band, where its sweep
      // begins. Without, first and last are the one band 0: to the nearest cell.
      const double trip =
          (bands_ ? g.trip_to_end_bands(*starts[i]) : std::sqrt(std::min(g.nearest_first, g.nearest_last))) /
          costs.speed;
      const double sweep = costs.sweep_time == SweepTime::kLanes
                               ? (g.extents + g.changes) / costs.speed + costs.steps_per_band * g.bands
                               : static_cast<double>(g.cells) / costs.cells_per_step;
      finish[i] = trip + sweep;
      if (base_steps_) finish[i] += (*base_steps_)[i];
    }
  }

 private:
  /// What the finishing time needs of a region, gathered cell by cell in rows of
  /// increasing y (so of non-decreasing band).
  struct Region {
    int cells = 0;
    int first = 0;
    int last = 0;
    /// Squared distances (m^2) from the start to the nearest cell of the first and of
    /// the last band.
    double nearest_first = std::numeric_limits<double>::infinity();
    double nearest_last = std::numeric_limits<double>::infinity();
    /// A band's cells in the region: their x and y extent (m), the sum of their y (m)
    /// and their number.
    struct Band {
      double x_min = 0.0, x_max = 0.0, y_min = 0.0, y_max = 0.0, y_sum = 0.0;
      int cells = 0;
      void add(const Vec2& c) {
        if (cells++ == 0) x_min = x_max = c.x(), y_min = y_max = c.y();
        x_min = std::min(x_min, c.x());
        x_max = std::max(x_max, c.x());
        y_min = std::min(y_min, c.y());
        y_max = std::max(y_max, c.y());
        y_sum += c.y();
      }
      double mean_y() const { return y_sum / cells; }
      /// From p (m) to the nearer of the band's ends, the rows' span counted from p.
      double distance(const Vec2& p) const { return distance_to_nearer_end(x_min, x_max, y_min, y_max, p); }
    };
    /// The lanes' geometry (with bands): the band being gathered; the bands closed,
    /// their number, their extents summed (m), the paths between the ends of
    /// neighbouring ones summed (m), and the first and the last of them.
    Band open;
    int bands = 0;
    double extents = 0.0, changes = 0.0;
    Band first_band, last_band;
    /// From the start (m) to the nearer end of the first or the last band (after close_band()).
    double trip_to_end_bands(const Vec2& start) const {
      return std::min(first_band.distance(start), last_band.distance(start));
    }
    /// Cell `c` (its centre, m) of `band`, d2 (m^2) from the start.
    void add(int band, const Vec2& c, double d2) {
      if (cells++ == 0) first = last = band;
      if (band == first) nearest_first = std::min(nearest_first, d2);
      if (band != last) {
        close_band();
        last = band;
        nearest_last = std::numeric_limits<double>::infinity();
      }
      nearest_last = std::min(nearest_last, d2);
      open.add(c);
    }
    /// Adds the band being gathered to the closed ones (called at a change of band, and
    /// once after the last cell).
    void close_band() {
      if (open.cells == 0) return;
      if (bands++ > 0) {
        const double dy = open.mean_y() - last_band.mean_y();
        changes += 0.5 * (std::hypot(open.x_min - last_band.x_min, dy) + std::hypot(open.x_max - last_band.x_max, dy));
      }
      extents += open.x_max - open.x_min;
      last_band = open;
      if (bands == 1) first_band = open;
      open = Band{};
    }
  };
  struct Line {
    double slope;
    double intercept;
    std::size_t robot;
    double value(double x) const { return slope * x + intercept; }
  };

  /// The lower envelope of the robots' lines on row y, left to right (k: the weight of
  /// the squared y distance).
  void build_envelope(double y, const std::vector<double>& weight, double k) {
    hull_.clear();
    for (std::size_t i : by_x_) {
      const Vec2& s = *(*starts_)[i];
      const double dy = y - s.y();
      const Line line{-2.0 * s.x(), s.x() * s.x() + k * dy * dy - weight[i], i};
      if (!hull_.empty() && hull_.back().slope == line.slope) {
        if (line.intercept >= hull_.back().intercept) continue;  // equal: the lower index stays
        hull_.pop_back();
      }
      // The last line is nowhere lowest once the new one meets the one before it no later
      // than the last does (slopes strictly falling, so the denominators are positive).
      while (hull_.size() >= 2) {
        const Line& a = hull_[hull_.size() - 2];
        const Line& b = hull_.back();
        if ((line.intercept - a.intercept) * (a.slope - b.slope) >
            (b.intercept - a.intercept) * (a.slope - line.slope)) {
          break;
        }
        hull_.pop_back();
      }
      hull_.push_back(line);
    }
  }

  const std::vector<Vec2>* cells_;
  const std::vector<std::optional<Vec2>>* starts_;
  const std::vector<int>* bands_;
  const std::vector<double>* base_steps_;
  /// Cell indices by (y, x), and where each row of equal y begins in it (plus the end).
  std::vector<std::size_t> order_;
  std::vector<std::size_t> row_begin_;
  /// The robots that take part, by start x.
  std::vector<std::size_t> by_x_;
  std::vector<Line> hull_;
  std::vector<Region> regions_;
};

/// Robots that take part.
double participants(const std::vector<std::optional<Vec2>>& starts) {
  return static_cast<double>(std::count_if(starts.begin(), starts.end(), [](const auto& s) { return s.has_value(); }));
}

/// Mean finishing time of the robots that take part.
double mean_of(const std::vector<double>& finish, const std::vector<std::optional<Vec2>>& starts) {
  double sum = 0.0;
  for (std::size_t i = 0; i < starts.size(); ++i) {
    if (starts[i]) sum += finish[i];
  }
  return sum / participants(starts);
}

/// (longest - shortest) / longest finishing time among the robots that take part: 0 is
/// perfect balance, 1 a robot with nothing to do.
double spread(const std::vector<double>& finish, const std::vector<std::optional<Vec2>>& starts) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = 0.0;
  for (std::size_t i = 0; i < starts.size(); ++i) {
    if (!starts[i]) continue;
    lo = std::min(lo, finish[i]);
    hi = std::max(hi, finish[i]);
  }
  return hi > 0.0 ? (hi - lo) / hi : 0.0;
}

/// Mean squared relative deviation of the finishing times from their mean: smooth where
/// spread() is not (it sees the two extremes only), so it judges the common step.
double imbalance(const std::vector<double>& finish, const std::vector<std::optional<Vec2>>& starts) {
  const double mean = mean_of(finish, starts);
  if (mean == 0.0) return 0.0;
  double sum = 0.0;
  for (std::size_t i = 0; i < starts.size(); ++i) {
    if (starts[i]) sum += (finish[i] - mean) * (finish[i] - mean);
  }
  return sum / participants(starts) / (mean * mean);
}

}  // namespace

double finish_steps(const std::vector<Vec2>& cells, const Vec2& start, const BalanceCosts& costs) {
  if (cells.empty()) return 0.0;
  double nearest = std::numeric_limits<double>::infinity();
  for (const Vec2& c : cells) nearest = std::min(nearest, (c - start).norm());
  return nearest / costs.speed + static_cast<double>(cells.size()) / costs.cells_per_step;
}

BalancedPartition balance_partition(const std::vector<Vec2>& cells, const std::vector<std::optional<Vec2>>& starts,
                                    const BalanceCosts& costs) {
  BalanceProblem problem;
  problem.cells = cells;
  problem.starts = starts;
  return balance_partition(problem, costs);
}

namespace {

BalancedPartition solve_balance(const BalanceProblem& problem, const BalanceCosts& costs);
/// The weights' iteration from `best` (weights 0) without base steps: each robot's own step.
BalancedPartition iterate_by_own_steps(RowPowerDiagram& diagram, const std::vector<std::optional<Vec2>>& starts,
                                       const BalanceCosts& costs, double gain, BalancedPartition best);
/// The same with base steps: one step for all robots.
BalancedPartition iterate_by_common_step(RowPowerDiagram& diagram, const std::vector<std::optional<Vec2>>& starts,
                                         const BalanceCosts& costs, double gain, BalancedPartition best);

bool same(const BalanceCosts& a, const BalanceCosts& b) {
  return a.speed == b.speed && a.cells_per_step == b.cells_per_step && a.sweep_time == b.sweep_time &&
         a.steps_per_band == b.steps_per_band && a.y_distance_weight == b.y_distance_weight &&
         a.max_iterations == b.max_iterations && a.tolerance == b.tolerance;
}

bool same(const BalanceProblem& a, const BalanceProblem& b) {
  return a.cells == b.cells && a.bands == b.bands && a.starts == b.starts && a.base_steps == b.base_steps;
}

/// The last problem balanced in this process and its answer: the agents of an
/// in-process run all balance the same problem at the same step, and the answer is a
/// function of the problem alone, so the N - 1 others take a copy.
struct LastBalance {
  std::mutex mutex;
  std::optional<BalanceProblem> problem;
  BalanceCosts costs;
  BalancedPartition answer;
};

LastBalance& last_balance() {
  static LastBalance last;
  return last;
}

}  // namespace

BalancedPartition balance_partition(const BalanceProblem& problem, const BalanceCosts& costs) {
  LastBalance& last = last_balance();
  {
    const std::lock_guard<std::mutex> lock(last.mutex);
    if (last.problem && same(last.costs, costs) && same(*last.problem, problem)) return last.answer;
  }
  BalancedPartition answer = solve_balance(problem, costs);
  const std::lock_guard<std::mutex> lock(last.mutex);
  last.problem = problem;
  last.costs = costs;
  last.answer = answer;
  return answer;
}

namespace {

BalancedPartition solve_balance(const BalanceProblem& problem, const BalanceCosts& costs) {
  if (!(costs.speed > 0.0) || !(costs.cells_per_step > 0.0) || !(costs.y_distance_weight > 0.0)) {
    throw std::invalid_argument("balance_partition: speed, cells_per_step and y_distance_weight must be positive");
  }
  const std::vector<Vec2>& cells = problem.cells;
  const std::vector<std::optional<Vec2>>& starts = problem.starts;
  const bool banded = !problem.bands.empty();
  if (costs.sweep_time == SweepTime::kLanes && !banded && !cells.empty()) {
    throw std::invalid_argument("balance_partition: timing the sweep by lanes needs the cells' bands");
  }
  if (banded && problem.bands.size() != cells.size()) {
    throw std::invalid_argument("balance_partition: " + std::to_string(problem.bands.size()) + " bands for " +
                                std::to_string(cells.size()) + " cells");
  }
  if (!problem.base_steps.empty() && problem.base_steps.size() != starts.size()) {
    throw std::invalid_argument("balance_partition: " + std::to_string(problem.base_steps.size()) + " base steps for " +
                                std::to_string(starts.size()) + " robots");
  }
  const double active = participants(starts);
  RowPowerDiagram diagram(cells, starts, banded ? &problem.bands : nullptr,
                          problem.base_steps.empty() ? nullptr : &problem.base_steps);
  BalancedPartition best;
  best.weight.assign(starts.size(), 0.0);
  diagram.evaluate(best.weight, costs, best.owner, best.finish_steps);
  if (active < 2.0 || cells.empty()) return best;
  // The weights' scale: growing w_i by dw moves each bisector of robot i by dw / (2 d)
  // toward the neighbour d away, so its region gains about 2 dw of area (m^2) for regions
  // of side d. A step of A / (2 n) times the relative time gap then aims at the share of
  // the field's area A (the cells' bounding box) that closes the gap.
  Vec2 lo = cells.front(), hi = cells.front();
  for (const Vec2& c : cells) {
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  const Vec2 extent = hi - lo;
  const double area = std::max(extent.x(), 1e-9) * std::max(extent.y(), 1e-9);
  const double gain = area / (2.0 * active);
  return problem.base_steps.empty() ? iterate_by_own_steps(diagram, starts, costs, gain, std::move(best))
                                    : iterate_by_common_step(diagram, starts, costs, gain, std::move(best));
}

BalancedPartition iterate_by_own_steps(RowPowerDiagram& diagram, const std::vector<std::optional<Vec2>>& starts,
                                       const BalanceCosts& costs, double gain, BalancedPartition best) {
  // Each robot's own step: one for all stalls where a boundary's cells change hands in
  // lumps (rows of cells, whole bands), the lumps of one robot holding back the rest.
  std::vector<double> step(starts.size(), gain);
  std::vector<double> last_gap(starts.size(), 0.0);
  std::vector<double> weight = best.weight;
  std::vector<double> finish = best.finish_steps;
  double best_spread = spread(finish, starts);
  std::vector<int> owner;
  for (int it = 1; it <= costs.max_iterations && best_spread > costs.tolerance; ++it) {
    const double mean = mean_of(finish, starts);
    for (std::size_t i = 0; i < starts.size(); ++i) {
      if (!starts[i]) continue;
      const double gap = (mean - finish[i]) / mean;
      step[i] *= gap * last_gap[i] < 0.0 ? 0.5 : 1.1;  // crossed the mean: overshot
      last_gap[i] = gap;
      weight[i] += step[i] * gap;
    }
    diagram.evaluate(weight, costs, owner, finish);
    if (const double now = spread(finish, starts); now < best_spread) {
      best = BalancedPartition{owner, weight, finish, it};
      best_spread = now;
    }
  }
  return best;
}

BalancedPartition iterate_by_common_step(RowPowerDiagram& diagram, const std::vector<std::optional<Vec2>>& starts,
                                         const BalanceCosts& costs, double gain, BalancedPartition best) {
  // A step accepted only when the finishing times come closer on the whole (imbalance),
  // halved when they do not: with base steps the times cannot all meet, and each robot's
  // own step (iterate_by_own_steps) grew without bound for the robots nearly done, far
  // away, which then took the cells (E6, 6 robots killed at random: 3620 steps against
  // 3336 this way, tuning seeds 1-12).
  std::vector<double> weight = best.weight;
  std::vector<double> finish = best.finish_steps;
  double best_spread = spread(finish, starts);
  BalancedPartition accepted = best;
  double accepted_imbalance = imbalance(finish, starts);
  std::vector<int> owner;
  for (int it = 1; it <= costs.max_iterations && best_spread > costs.tolerance; ++it) {
    const double mean = mean_of(finish, starts);
    for (std::size_t i = 0; i < starts.size(); ++i) {
      if (starts[i]) weight[i] += gain * (mean - finish[i]) / mean;
    }
    diagram.evaluate(weight, costs, owner, finish);
    if (owner == accepted.owner) {
      finish = accepted.finish_steps;
      gain *= 1.5;  // no cell changed hands: a step too short to matter
      continue;
    }
    const double now = imbalance(finish, starts);
    if (now < accepted_imbalance) {
      accepted = BalancedPartition{owner, weight, finish, it};
      accepted_imbalance = now;
      gain *= 1.2;  // closer: a little longer steps
      if (spread(finish, starts) < best_spread) {
        best = accepted;
        best_spread = spread(finish, starts);
      }
    } else {
      // Overshot or stalled: back to the last accepted weights, with shorter steps.
      weight = accepted.weight;
      finish = accepted.finish_steps;
      gain *= 0.5;
    }
  }
  return best;
}

}  // namespace
}  // namespace swarm
