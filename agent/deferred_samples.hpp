#pragma once
/// Peers' samples of one topic that lie beyond what this agent may take yet (it was
/// stopped, and its peers went on, so their samples came first). They wait until it has
/// caught up, at most kMaxDeferredSamples of them; one past that, or one still waiting at
/// the end of the run (a forged step), is refused with the reason. No DDS here.
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "common/types.hpp"

namespace swarm {

/// Samples of one topic that may wait for this agent to catch up.
inline constexpr std::size_t kMaxDeferredSamples = 4096;

template <class Value>
class DeferredSamples {
 public:
  bool empty() const { return held_.empty(); }

  /// Keeps `value`, robot `robot`'s of step `step`, until release_up_to's horizon reaches
  /// `step`. @returns why it is refused (too many wait already), or empty.
  std::string hold(const Value& value, int robot, Step step, Step horizon) {
    if (held_.size() >= kMaxDeferredSamples) return beyond(robot, step, horizon);
    held_.push_back(Held{value, robot, step});
    return {};
  }

  /// Hands each held value of a step up to `horizon` to `take`, in the order they came,
  /// and keeps the rest; `refuse(why)` for those that no longer fit.
  template <class Take, class Refuse>
  void release_up_to(Step horizon, Take take, Refuse refuse) {
    if (held_.empty()) return;
    std::vector<Held> waiting;
    waiting.swap(held_);
    for (const Held& h : waiting) {
      if (h.step <= horizon) {
        take(h.value);
      } else if (const std::string why = hold(h.value, h.robot, h.step, horizon); !why.empty()) {
        refuse(why);
      }
    }
  }

  /// At the end of the run: `refuse(why)` for every value still held, which is then dropped.
  template <class Refuse>
  void refuse_all(Step last_step, Refuse refuse) {
    for (const Held& h : held_) {
      refuse("step " + std::to_string(h.step) + " of robot " + std::to_string(h.robot) +
             " still lies beyond the run's last step " + std::to_string(last_step));
    }
    held_.clear();
  }

 private:
  struct Held {
    Value value;
    int robot;
    Step step;
  };
  static std::string beyond(int robot, Step step, Step horizon) {
    return "step " + std::to_string(step) + " of robot " + std::to_string(robot) + " lies beyond step " +
           std::to_string(horizon);
  }
  std::vector<Held> held_;
};

}  // namespace swarm
