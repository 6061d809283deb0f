#pragma once
#include <algorithm>
#include <chrono>
#include <cstddef>
#include <utility>
#include <vector>

#include "common/types.hpp"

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

/// Which steps of a run get a progress line for the launcher (swarm_world and swarm_observe
/// --progress-lines): the first step at or past each step the launcher acts at (its
/// schedule, --progress-at), and one at most every `period` otherwise. A line at every step
/// would wake the launcher ~1500 times a second in a 10-robot lockstep run: a process and
/// a context switch per step that the lockstep does not need.
class ProgressLineGate {
 public:
  using Clock = std::chrono::steady_clock;
  /// @param wanted steps the launcher acts at, in any order
  ProgressLineGate(std::vector<Step> wanted, Clock::duration period) : wanted_(std::move(wanted)), period_(period) {
    std::sort(wanted_.begin(), wanted_.end());
  }
  /// Whether step `k` (the run's steps in increasing order) gets a line at `now`.
  bool due(Step k, Clock::time_point now = Clock::now()) {
    bool line = !printed_ || now - last_ >= period_;
    while (next_ < wanted_.size() && wanted_[next_] <= k) {
      line = true;
      ++next_;
    }
    if (line) {
      printed_ = true;
      last_ = now;
    }
    return line;
  }

 private:
  std::vector<Step> wanted_;
  std::size_t next_ = 0;
  Clock::duration period_;
  bool printed_ = false;
  Clock::time_point last_{};
};

/// How often the launcher hears of the step between the steps of its schedule (its
/// progress bar redraws every 0.1 s at most).
inline constexpr std::chrono::milliseconds kProgressLinePeriod{100};

/// The command-line options of the progress lines (swarm_world, swarm_observe).
struct ProgressLineOptions {
  bool lines = false;
  std::vector<Step> at;
  /// Adds --progress-lines and --progress-at to a CLI11 app.
  template <class App>
  void add_to(App& app) {
    app.add_flag("--progress-lines", lines,
                 "print 'progress STEP PCT LIVE' lines on stdout (for the launcher): at the first step at or past "
                 "each step of --progress-at, and every 0.1 s otherwise");
    app.add_option("--progress-at", at, "steps the launcher acts at (comma-separated), with --progress-lines")
        ->delimiter(',');
  }
  ProgressLineGate gate() const { return ProgressLineGate(at, kProgressLinePeriod); }
};

/// How often a long discovery says what it still lacks.
inline constexpr std::chrono::seconds kDiscoveryProgressPeriod{60};

}  // namespace swarm
