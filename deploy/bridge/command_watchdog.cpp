#include "deploy/bridge/command_watchdog.hpp"

namespace swarm::bridge {

bool CommandWatchdog::take(Vec2 velocity, Step step, Clock::time_point arrived) {
  if (newest_ && step <= newest_->step) return false;  // a late or repeated one gets no more periods
  newest_ = Taken{velocity, step, arrived, 0};
  return true;
}

CommandWatchdog::Decision CommandWatchdog::apply(Clock::time_point now) {
  Decision d;
  if (!newest_) return d;
  d.age_s = std::chrono::duration<double>(now - newest_->arrived).count();
  if (now - newest_->arrived > max_age_) {
    d.hold = Hold::kStale;
    return d;
  }
  if (newest_->applied_periods >= max_periods_) {
    d.hold = Hold::kPeriodsUsed;
    return d;
  }
  ++newest_->applied_periods;
  d.hold = Hold::kNone;
  d.velocity = newest_->velocity;
  d.step = newest_->step;
  return d;
}

}  // namespace swarm::bridge
