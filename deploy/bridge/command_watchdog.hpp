#pragma once
/// The bridge's command watchdog (docs/robot-bridge.md, "The bridge"): which of the
/// agent's commands the robot applies in a control period, if any. Pure, no DDS.
#include <chrono>
#include <optional>

#include "common/types.hpp"

namespace swarm::bridge {

class CommandWatchdog {
 public:
  using Clock = std::chrono::steady_clock;

  /// Why apply() holds the robot still.
  enum class Hold {
    kNone,        ///< it applies the newest command
    kNoCommand,   ///< none came yet
    kStale,       ///< the newest is older than the watchdog's age
    kPeriodsUsed  ///< the newest was applied for its max_periods already
  };
  struct Decision {
    /// m per control period, mission frame (zero unless hold is kNone).
    Vec2 velocity{0.0, 0.0};
    /// The applied command's step (0 unless hold is kNone).
    Step step = 0;
    Hold hold = Hold::kNoCommand;
    /// Age (s) of the newest command, 0 if none came.
    double age_s = 0.0;
  };

  /// A command older than `max_age` is stale; one command is applied in at most
  /// `max_periods` periods (the agent kept its path clear for that many).
  CommandWatchdog(Clock::duration max_age, Step max_periods) : max_age_(max_age), max_periods_(max_periods) {}

  /// Takes the agent's command of `step` that arrived at `arrived`.
  /// @return false (ignored) if this step or a newer one was taken before: a late
  /// command, overtaken, or a repeated one
  bool take(Vec2 velocity, Step step, Clock::time_point arrived);

  /// What the robot applies in the control period that begins at `now`; call once per
  /// period. Held after max_periods applications too, however young the command: a loop
  /// that ran late and then caught up would apply one command at more period boundaries
  /// than the agent kept clear within the watchdog's age.
  Decision apply(Clock::time_point now);

  Step max_periods() const { return max_periods_; }

 private:
  struct Taken {
    Vec2 velocity;
    Step step;
    Clock::time_point arrived;
    Step applied_periods = 0;
  };
  Clock::duration max_age_;
  Step max_periods_;
  std::optional<Taken> newest_;
};

}  // namespace swarm::bridge
