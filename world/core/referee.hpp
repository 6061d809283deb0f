#pragma once
/// Ground truth of a mission without a simulator: robots (or robot bridges) report their
/// true poses, as motion capture on a test field would, and the referee turns them into
/// the metrics of docs/spec.md, with the same coverage model as WorldSim: each robot's
/// sensing disk swept along the straight path between two of its reported poses.
/// swarm_observe gathers what every robot reported during a period and calls observe().
#include <optional>
#include <utility>
#include <vector>

#include "common/disk_sweep.hpp"
#include "common/grid.hpp"
#include "common/mission.hpp"
#include "common/summary.hpp"
#include "world/core/area_sensing.hpp"
#include "world/core/contact_watch.hpp"
#include "world/core/coverage_metrics.hpp"

namespace swarm {

class Referee {
 public:
  /// @throws std::invalid_argument for a mission it cannot referee (obstacles or targets:
  ///         the bridges do not simulate them).
  explicit Referee(const MissionConfig& mission);
  Referee(const Referee&) = delete;
  Referee& operator=(const Referee&) = delete;

  /// The positions (m, mission frame) each robot reported during period `step` (after
  /// the last one observed), in the order it reported them, each with the time it held
  /// (s, one clock for all robots); none: nothing new. A robot's first position places
  /// its disk, each later one sweeps it from the one before, so the path swept is the
  /// chain of the very poses the robot's sensing gave its agent. Contacts (ContactWatch,
  /// at two body radii) are checked up to `contacts_until_s`: leave the reports of that
  /// time room to arrive.
  /// @return the contacts that began
  /// @throws std::invalid_argument for a wrong number of robots or a step not after the last
  std::vector<Contact> observe(Step step, const std::vector<std::vector<TimedPosition>>& reported,
                               double contacts_until_s);

  const CoverageMetrics& coverage() const { return metrics_; }
  const ContactWatch& contacts() const { return contacts_; }
  /// Full coverage (with stop_on_full_coverage) or the step limit.
  bool done() const;
  /// The summary so far (wall-clock fields left at zero; silent_robot_steps: periods in
  /// which a robot reported nothing new).
  RunSummary summary() const;

 private:
  MissionConfig mission_;
  Grid grid_;
  CoverageMetrics metrics_;
  AreaSensing area_;
  std::vector<DiskSweep> sweeps_;
  std::vector<std::optional<Vec2>> last_;
  ContactWatch contacts_;
  std::int64_t silent_ = 0;
  std::optional<Step> step_;
  std::optional<double> area_at_full_pct_;
};

}  // namespace swarm
