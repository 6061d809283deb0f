#pragma once
/// Contacts of robots that report their true poses on their own clocks (robot bridges,
/// motion capture): each robot's path is the straight line between two of its stamped
/// reports, and two robots touch when their centres come closer than a distance at some
/// instant. Time is checked only as far as every reporting robot's path is known (its
/// last report); a robot silent for longer than `silent_after_s` stands at its last
/// report (a dead robot stays where it died) and holds nobody back. Checking the instant, not the period, keeps the count true when the
/// robots' clocks are out of phase: a robot that crosses where another was a moment ago
/// touches nothing.
#include <limits>
#include <optional>
#include <set>
#include <utility>
#include <vector>

#include "common/types.hpp"

namespace swarm {

/// A position (m, mission frame) at a time (s, of one clock for all reporters).
struct TimedPosition {
  double t_s = 0.0;
  Vec2 position{0.0, 0.0};
};

/// Two robots closer than the touch distance: where a contact began.
struct Contact {
  int a = 0, b = 0;
  /// When (s) and how close (m, centre to centre) they came, and where they were then.
  double t_s = 0.0;
  double distance = 0.0;
  Vec2 a_at{0.0, 0.0}, b_at{0.0, 0.0};
};

class ContactWatch {
 public:
  /// @param touch centre distance (m) under which two robots touch
  /// @param silent_after_s a robot whose last report is older than this (s, before the
  ///        time checked up to) has stopped: it stands there
  /// @throws std::invalid_argument for robots < 1, touch <= 0 or silent_after_s <= 0
  ContactWatch(int robots, double touch, double silent_after_s = 1.0);

  /// Robot `robot` was at `at`. Reports of one robot come in time order; an older one
  /// than its last is ignored (a duplicate, or one overtaken).
  /// @throws std::invalid_argument for a robot out of range
  void report(int robot, const TimedPosition& at);

  /// Checks every pair from the last check up to `until_s`, or less: up to the last report
  /// of every robot that has not stopped (a report older than the last check, which
  /// came after a robot was taken for stopped, only shapes the path after it).
  /// @return the contacts that began: a pair counts again only after a check in which it
  ///         did not touch
  std::vector<Contact> advance(double until_s);

  int contacts() const { return contacts_; }
  /// The closest two robots came so far (distance infinite: none checked yet).
  const Contact& closest() const { return closest_; }

 private:
  /// Robot `i`'s position at `t`, if it has reported by then (the first report: it exists).
  bool position_at(std::size_t i, double t, Vec2& out) const;

  /// How far every path is known, at most `until_s`.
  double known_until(double until_s) const;

  double touch_;
  double silent_after_s_;
  std::vector<std::vector<TimedPosition>> paths_;
  std::optional<double> checked_until_;
  std::set<std::pair<int, int>> touching_;
  int contacts_ = 0;
  Contact closest_{0, 0, 0.0, std::numeric_limits<double>::infinity(), {0.0, 0.0}, {0.0, 0.0}};
};

}  // namespace swarm
