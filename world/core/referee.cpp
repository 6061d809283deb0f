#include "world/core/referee.hpp"

#include <stdexcept>
#include <string>

#include "common/obstacle_geometry.hpp"

namespace swarm {
Referee::Referee(const MissionConfig& mission)
    : mission_(mission),
      grid_(mission.field, mission.grid_length()),
      metrics_(grid_),
      area_(mission.field, mission.grid_length() / kAreaPointsPerCell, mission.sensing_range),
      last_(static_cast<std::size_t>(mission.robots.count)),
      contacts_(mission.robots.count, 2.0 * mission.robots.body_radius) {
  if (!mission.obstacles.empty() || !mission.targets.empty()) {
    throw std::invalid_argument("the referee of reported poses takes missions without obstacles and targets (robot "
                                "bridges do not simulate them); this one has " +
                                std::to_string(mission.obstacles.size()) + " obstacles and " +
                                std::to_string(mission.targets.size()) + " targets");
  }
  for (int i = 0; i < mission.robots.count; ++i) sweeps_.emplace_back(grid_, mission.sensing_range);
}

std::vector<Contact> Referee::observe(Step step, const std::vector<std::vector<TimedPosition>>& reported,
                                     double contacts_until_s) {
  if (reported.size() != last_.size()) {
    throw std::invalid_argument("referee: " + std::to_string(reported.size()) + " paths for " +
                                std::to_string(last_.size()) + " robots");
  }
  if (step_ && step <= *step_) throw std::invalid_argument("referee: step " + std::to_string(step) + " not after " + std::to_string(*step_));
  for (std::size_t i = 0; i < reported.size(); ++i) {
    if (reported[i].empty() && last_[i]) ++silent_;  // held still, or its reports did not come
    for (const auto& [t_s, p] : reported[i]) {
      contacts_.report(static_cast<int>(i), TimedPosition{t_s, p});
      if (!last_[i]) {
        metrics_.add_visits(sweeps_[i].place(p));
        area_.sweep(p, p);
      } else {
        metrics_.add_visits(sweeps_[i].move(*last_[i], p));
        area_.sweep(*last_[i], p);
      }
      last_[i] = p;
    }
  }
  metrics_.end_step(step);
  step_ = step;
  if (!area_at_full_pct_ && metrics_.full()) area_at_full_pct_ = area_.sensed_pct();
  return contacts_.advance(contacts_until_s);
}

bool Referee::done() const {
  if (mission_.termination.stop_on_full_coverage && metrics_.full()) return true;
  return step_ && *step_ >= static_cast<Step>(mission_.termination.max_steps);
}

RunSummary Referee::summary() const {
  RunSummary s = coverage_summary(mission_, mission_.robots.count, metrics_, area_at_full_pct_.value_or(area_.sensed_pct()));
  s.robot_collisions = contacts_.contacts();
  s.collisions = s.robot_collisions;
  s.steps = step_.value_or(0);
  s.silent_robot_steps = silent_;
  int live = 0;
  for (const auto& p : last_) live += p ? 1 : 0;
  s.live_robots = live;
  return s;
}

}  // namespace swarm
