#pragma once
/// Who is alive, as one agent holds it: the robots the world (in lockstep) lists alive,
/// when each died, the deaths each came back from (its earlier incarnations), and who is
/// out of the search (retired: dead, or disabled by a hardware failure). Pure; every
/// agent that reads the same live lists at the same steps holds the same membership.
#include <cstddef>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include "common/types.hpp"

namespace swarm {

class Membership {
 public:
  /// [dead from, back from) steps of one earlier death.
  using Death = std::pair<Step, Step>;

  /// `robots` robots, all alive.
  explicit Membership(std::size_t robots);

  /// The robots listed alive at step `now` (none yet observed: nullopt). In id order: a
  /// dead robot listed again is back (a new incarnation), and a live robot missing is
  /// dead from `now`, after which `died` is called for it (it may retire it).
  void set_live(const std::vector<RobotId>& live, std::optional<Step> now, const std::function<void(RobotId)>& died);

  bool dead(RobotId j) const { return dead_[j]; }
  std::size_t dead_count() const { return dead_count_; }
  std::size_t size() const { return dead_.size(); }
  /// The step robot `j`'s current death began, if it is dead (and died once observed).
  const std::optional<Step>& dead_since(RobotId j) const { return dead_since_[j]; }
  const std::vector<Death>& past_deaths(RobotId j) const { return past_deaths_[j]; }
  /// If robot `j` was dead at `step` (it is, or it was and came back since): the step its
  /// death began. A claim of `j` for such a step comes from an old incarnation.
  std::optional<Step> dead_at(RobotId j, Step step) const;

  /// Out of the search: dead, or disabled. Its cells went to the others (with
  /// repartition_on_failure) and it helps nobody.
  bool retired(RobotId j) const { return retired_[j]; }
  const std::vector<bool>& retired() const { return retired_; }
  void retire(RobotId j) { retired_[j] = true; }

  /// Robot `j`'s state as a snapshot holds it (a restarted agent takes it over).
  void restore(RobotId j, bool retired, std::optional<Step> dead_since, std::vector<Death> past_deaths);

 private:
  /// Robot `j`, dead, is back from step `now`.
  void revive(RobotId j, std::optional<Step> now);

  std::vector<bool> dead_;
  std::vector<std::optional<Step>> dead_since_;
  std::vector<std::vector<Death>> past_deaths_;
  std::vector<bool> retired_;
  std::size_t dead_count_ = 0;
};

}  // namespace swarm
