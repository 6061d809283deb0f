#pragma once
#include <chrono>

namespace swarm {

/// Says when a long wait should report what it still lacks: once every `period` after
/// it started (the agents' and the world's discovery report every 60 s).
class ProgressTicker {
 public:
  using Clock = std::chrono::steady_clock;
  explicit ProgressTicker(Clock::duration period, Clock::time_point started = Clock::now())
      : period_(period), started_(started), next_(started + period) {}
  /// Whether a report is due at `now`; a due report moves the next one a period on.
  bool due(Clock::time_point now = Clock::now()) {
    if (now <= next_) return false;
    next_ += period_;
    return true;
  }
  /// Seconds since the wait started.
  double elapsed_s(Clock::time_point now = Clock::now()) const {
    return std::chrono::duration<double>(now - started_).count();
  }

 private:
  Clock::duration period_;
  Clock::time_point started_;
  Clock::time_point next_;
};

/// How often a long discovery says what it still lacks.
inline constexpr std::chrono::seconds kDiscoveryProgressPeriod{60};

}  // namespace swarm
