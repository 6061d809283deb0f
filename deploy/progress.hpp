#pragma once
/// A one-line progress bar on stderr: step, coverage % and live robots.
#include <chrono>
#include <cstdio>

#include "common/types.hpp"

namespace swarm {

class ProgressBar {
 public:
  /// @param enabled false prints nothing; on a non-terminal it prints a line every few seconds.
  ProgressBar(bool enabled, int robots, int max_steps);
  void update(Step step, double coverage_pct, int live);
  /// Draws the last state once more and ends the line (idempotent).
  void finish();

 private:
  void draw(Step step, double coverage_pct, int live);

  bool enabled_;
  bool tty_;
  int robots_;
  int max_steps_;
  std::chrono::steady_clock::time_point last_;
  bool have_update_ = false;
  Step last_step_ = 0;
  double last_pct_ = 0.0;
  int last_live_ = 0;
};

}  // namespace swarm
