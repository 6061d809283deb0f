#include "agent/core/work_sharing.hpp"

namespace swarm {

HelpAssignment assign_help(const std::vector<CellWork>& cells, const std::vector<std::optional<Vec2>>& positions,
                           const HelpCosts& costs, const HelpAssignment& previous, const std::vector<bool>& busy) {
  const int n = static_cast<int>(cells.size());
  HelpAssignment out;
  out.works_in.assign(static_cast<std::size_t>(n), -1);
  std::vector<int> workers(static_cast<std::size_t>(n), 0);
  auto is_busy = [&busy](int i) { return i < static_cast<int>(busy.size()) && busy[i]; };
  for (int j = 0; j < n; ++j) {
    if (cells[j].remaining > 0 && !is_busy(j)) {
      out.works_in[j] = j;  // the owner works its own cell
      workers[j] = 1;
    }
  }
  for (int i = 0; i < n; ++i) {
    if (is_busy(i) || cells[i].remaining > 0 || !positions[i]) continue;
    const int before = i < static_cast<int>(previous.works_in.size()) ? previous.works_in[i] : -1;
    int best = -1;
    double best_score = 0.0;
    for (int j = 0; j < n; ++j) {
      if (cells[j].remaining == 0) continue;
      // Steps of sweeping left for each of the cell's robots if it joins.
      const double load =
          static_cast<double>(cells[j].remaining) / (costs.cells_per_step * static_cast<double>(workers[j] + 1));
      const double travel_steps = (cells[j].centroid - *positions[i]).norm() / costs.speed;
      // Not worth the trip: the work would be (nearly) done before it arrives, and every
      // step of travel over covered ground re-covers cells.
      if (costs.min_work_per_travel * travel_steps >= load) continue;
      const double gain = load - travel_steps;  // work left for it on arrival
      const double score = j == before ? costs.stickiness * gain : gain;
      if (score > best_score) {
        best_score = score;
        best = j;
      }
    }
    out.works_in[i] = best;
    if (best >= 0) ++workers[best];
  }
  // A cell with work and nobody on it (its owner is busy) is never left alone: the
  // nearest free robot takes it, worth the trip or not.
  for (int j = 0; j < n; ++j) {
    if (cells[j].remaining == 0 || workers[j] > 0) continue;
    int nearest = -1;
    double best_distance = 0.0;
    for (int i = 0; i < n; ++i) {
      if (out.works_in[i] >= 0 || is_busy(i) || cells[i].remaining > 0 || !positions[i]) continue;
      const double d = (cells[j].centroid - *positions[i]).norm();
      if (nearest < 0 || d < best_distance) {
        nearest = i;
        best_distance = d;
      }
    }
    if (nearest >= 0) {
      out.works_in[nearest] = j;
      ++workers[j];
    }
  }
  return out;
}

}  // namespace swarm
