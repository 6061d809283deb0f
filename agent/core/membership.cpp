#include "agent/core/membership.hpp"

namespace swarm {

Membership::Membership(std::size_t robots)
    : dead_(robots, false), dead_since_(robots, std::nullopt), past_deaths_(robots), retired_(robots, false) {}

void Membership::set_live(const std::vector<RobotId>& live, std::optional<Step> now,
                          const std::function<void(RobotId)>& died) {
  const std::size_t n = dead_.size();
  std::size_t listed_dead = 0;
  for (RobotId r : live) listed_dead += r < n && dead_[r] ? 1 : 0;
  if (listed_dead == 0 && live.size() + dead_count_ == n) return;  // nobody new is missing or back
  std::vector<bool> alive(n, false);
  for (RobotId r : live) {
    if (r < n) alive[r] = true;
  }
  for (std::size_t j = 0; j < n; ++j) {
    const auto id = static_cast<RobotId>(j);
    if (alive[j] && dead_[j]) revive(id, now);
    if (alive[j] || dead_[j]) continue;
    dead_[j] = true;
    if (now) dead_since_[j] = *now;
    ++dead_count_;
    if (!retired_[j]) died(id);
  }
}

void Membership::revive(RobotId j, std::optional<Step> now) {
  // Every agent reads the same live list at this step: all revive it here.
  dead_[j] = false;
  --dead_count_;
  retired_[j] = false;
  past_deaths_[j].emplace_back(dead_since_[j].value_or(0), now.value_or(0));
  dead_since_[j].reset();
}

std::optional<Step> Membership::dead_at(RobotId j, Step step) const {
  if (j >= dead_since_.size()) return std::nullopt;
  if (dead_since_[j] && step >= *dead_since_[j]) return dead_since_[j];
  for (const auto& [from, back] : past_deaths_[j]) {
    if (step >= from && step < back) return from;
  }
  return std::nullopt;
}

void Membership::restore(RobotId j, bool retired, std::optional<Step> dead_since, std::vector<Death> past_deaths) {
  if (dead_[j]) --dead_count_;
  retired_[j] = retired;
  dead_[j] = dead_since.has_value();
  dead_since_[j] = dead_since;
  past_deaths_[j] = std::move(past_deaths);
  dead_count_ += dead_[j] ? 1 : 0;
}

}  // namespace swarm
