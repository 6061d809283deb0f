#include "deploy/progress.hpp"

#include <string>
#include <unistd.h>

namespace swarm {

ProgressBar::ProgressBar(bool enabled, int robots, int max_steps)
    : enabled_(enabled), tty_(isatty(STDERR_FILENO) != 0), robots_(robots), max_steps_(max_steps),
      last_(std::chrono::steady_clock::now() - std::chrono::hours(1)) {}

void ProgressBar::update(Step step, double coverage_pct, int live) {
  if (!enabled_) return;
  last_step_ = step;
  last_pct_ = coverage_pct;
  last_live_ = live;
  have_update_ = true;
  const auto now = std::chrono::steady_clock::now();
  const auto period = tty_ ? std::chrono::milliseconds(100) : std::chrono::milliseconds(5000);
  if (now - last_ < period) return;
  last_ = now;
  draw(step, coverage_pct, live);
}

void ProgressBar::draw(Step step, double coverage_pct, int live) {
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(coverage_pct / 100.0 * kWidth + 0.5);
  std::string bar(static_cast<std::size_t>(std::max(0, std::min(kWidth, filled))), '#');
  bar.resize(kWidth, '-');
  std::fprintf(stderr, "%s[%s] step %6u/%d  coverage %6.2f%%  live %d/%d%s", tty_ ? "\r" : "", bar.c_str(), step,
               max_steps_, coverage_pct, live, robots_, tty_ ? "  " : "\n");
  std::fflush(stderr);
}

void ProgressBar::finish() {
  if (!enabled_ || !have_update_) return;
  draw(last_step_, last_pct_, last_live_);  // the final state, whatever the throttle skipped
  if (tty_) std::fprintf(stderr, "\n");
  have_update_ = false;
}

}  // namespace swarm
