#include "agent/core/target_tracker.hpp"

#include <algorithm>
#include <stdexcept>

namespace swarm {

void TargetTracker::observe(Step step, const Vec2& own, const std::vector<TargetOffset>& detected,
                            const std::vector<TargetOffset>& bodies) {
  bodies_before_.swap(bodies_now_);
  bodies_now_.clear();
  bodies_.clear();
  for (const TargetOffset& b : bodies) {
    const Vec2 position = own + b.offset;
    MovingBody body{b.offset, std::nullopt};
    if (const auto before = bodies_before_.find(b.id); before != bodies_before_.end()) {
      body.velocity = position - before->second;
    }
    bodies_now_[b.id] = position;
    bodies_.push_back(body);
  }
  seen_before_.swap(seen_now_);
  seen_now_.clear();
  velocity_before_.swap(own_velocity_);
  own_velocity_.clear();
  for (const TargetOffset& d : detected) {
    TargetReport seen{d.id, self_, step, Vec2(own + d.offset)};
    const auto before = seen_before_.find(seen.target);
    const auto velocity_before = velocity_before_.find(seen.target);
    if (before != seen_before_.end() && alpha_ > 0.0 && velocity_before != velocity_before_.end()) {
      const Vec2 predicted = before->second + velocity_before->second;
      const Vec2 residual = seen.position - predicted;
      seen.position = predicted + alpha_ * residual;
      own_velocity_[seen.target] = velocity_before->second + beta_ * residual;
    } else if (before != seen_before_.end()) {
      own_velocity_[seen.target] = seen.position - before->second;
    }
    seen_now_[seen.target] = seen.position;
    auto [unsent, first] = unsent_.try_emplace(seen.target, seen, seen);
    if (!first) unsent->second.second = seen;
    if (merge_report(seen)) {
      pending_reports_.push_back(seen);
      leading_ = true;
    }
  }
}

void TargetTracker::smooth(double alpha, double beta) {
  if (!(alpha > 0.0 && alpha <= 1.0 && beta >= 0.0 && beta <= 2.0)) {
    throw std::invalid_argument("target tracker: alpha-beta gains out of (0, 1] x [0, 2]");
  }
  alpha_ = alpha;
  beta_ = beta;
}

bool TargetTracker::merge_report(const TargetReport& report) {
  auto [it, inserted] = known_.try_emplace(report.target, report);
  if (inserted) return true;
  TargetReport& known = it->second;
  if (report.step < known.step || (report.step == known.step && report.reporter < known.reporter)) {
    known = report;
  }
  return false;
}

void TargetTracker::merge_sighting(const TargetReport& sighting) {
  auto& by_step = shared_[sighting.target];
  auto [it, inserted] = by_step.try_emplace(sighting.step, sighting);
  if (!inserted && sighting.reporter < it->second.reporter) it->second = sighting;
  while (by_step.size() > 2) by_step.erase(by_step.begin());
}

void TargetTracker::add_own_sightings(CoverageDelta& delta) {
  for (const auto& [id, first_last] : unsent_) {
    if (first_last.first.step != first_last.second.step) delta.sightings.push_back(first_last.first);
    delta.sightings.push_back(first_last.second);
  }
  unsent_.clear();
  for (const auto& sighting : delta.sightings) merge_sighting(sighting);
}

std::vector<TargetReport> TargetTracker::take_reports() {
  std::vector<TargetReport> out;
  out.swap(pending_reports_);
  return out;
}

std::optional<Vec2> TargetTracker::seen_now(int target) const {
  const auto it = seen_now_.find(target);
  if (it == seen_now_.end()) return std::nullopt;
  return it->second;
}

Vec2 TargetTracker::shared_velocity(int target) const {
  const auto shared = shared_.find(target);
  if (shared == shared_.end() || shared->second.size() < 2) return Vec2(0.0, 0.0);
  const TargetReport& prev = shared->second.begin()->second;
  const TargetReport& last = shared->second.rbegin()->second;
  return (last.position - prev.position) / static_cast<double>(last.step - prev.step);
}

Vec2 TargetTracker::velocity(int target) const {
  if (const auto own = own_velocity_.find(target); own != own_velocity_.end()) return own->second;
  const auto now = bodies_now_.find(target);
  const auto before = bodies_before_.find(target);
  if (now != bodies_now_.end() && before != bodies_before_.end()) return now->second - before->second;
  return shared_velocity(target);
}

Vec2 TargetTracker::predicted(int target, Step step) const {
  const TargetReport& last = last_shared(target);
  if (step <= last.step) return last.position;
  const Vec2 v = shared_velocity(target);
  // No further than kMaxPredictionSteps: a target unseen for long has turned or bounced.
  const Step ahead = std::min<Step>(step - last.step, kMaxPredictionSteps);
  Vec2 p = last.position + v * static_cast<double>(ahead);
  p.x() = std::clamp(p.x(), 0.0, field_.width);
  p.y() = std::clamp(p.y(), 0.0, field_.height);
  return p;
}

std::optional<LostTargetSearch> TargetTracker::search_if_lost(int target, Step now, const Vec2& own,
                                                              const Vec2& predicted_position, double arrived) {
  const TargetReport& last_seen = last_shared(target);
  const Step unseen_for = now > last_seen.step ? now - last_seen.step : 0;
  const auto searching = searching_since_.find(target);
  const bool still_lost = searching != searching_since_.end() && searching->second == last_seen.step;
  if (!still_lost && !(unseen_for > kLostAfterSteps && (own - predicted_position).norm() < arrived))
    return std::nullopt;
  searching_since_[target] = last_seen.step;
  // Wherever it went since, it is within its speed times those steps of where it was
  // seen (growing for as long as the prediction ran).
  const Step steps = std::min(unseen_for, kMaxPredictionSteps);
  return LostTargetSearch{last_seen.position,
                          std::max(kMinSearchRadius, shared_velocity(target).norm() * static_cast<double>(steps))};
}

}  // namespace swarm
