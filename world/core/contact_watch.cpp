#include "world/core/contact_watch.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "common/obstacle_geometry.hpp"

namespace swarm {

ContactWatch::ContactWatch(int robots, double touch, double silent_after_s)
    : touch_(touch), silent_after_s_(silent_after_s) {
  if (robots < 1) throw std::invalid_argument("contact watch: " + std::to_string(robots) + " robots");
  if (!(touch > 0.0)) throw std::invalid_argument("contact watch: touch distance " + std::to_string(touch) + " m");
  if (!(silent_after_s > 0.0)) {
    throw std::invalid_argument("contact watch: silent after " + std::to_string(silent_after_s) + " s");
  }
  paths_.resize(static_cast<std::size_t>(robots));
}

void ContactWatch::report(int robot, const TimedPosition& at) {
  if (robot < 0 || static_cast<std::size_t>(robot) >= paths_.size()) {
    throw std::invalid_argument("contact watch: robot " + std::to_string(robot) + " out of range");
  }
  auto& path = paths_[static_cast<std::size_t>(robot)];
  if (!path.empty() && at.t_s <= path.back().t_s) return;
  path.push_back(at);
}

bool ContactWatch::position_at(std::size_t i, double t, Vec2& out) const {
  const auto& path = paths_[i];
  if (path.empty() || t < path.front().t_s) return false;
  const auto after = std::upper_bound(path.begin(), path.end(), t,
                                      [](double time, const TimedPosition& p) { return time < p.t_s; });
  if (after == path.end()) {
    out = path.back().position;  // it stands at its last report
    return true;
  }
  const auto& b = *after;
  const auto& a = *(after - 1);
  const double f = (t - a.t_s) / (b.t_s - a.t_s);
  out = a.position + f * (b.position - a.position);
  return true;
}

double ContactWatch::known_until(double until_s) const {
  double known = until_s;
  for (const auto& path : paths_) {
    if (!path.empty() && path.back().t_s >= until_s - silent_after_s_) known = std::min(known, path.back().t_s);
  }
  return known;
}

std::vector<Contact> ContactWatch::advance(double until_s) {
  std::vector<Contact> begun;
  // A robot's report that is still on its way must not be taken for standing still.
  until_s = known_until(until_s);
  if (checked_until_ && until_s <= *checked_until_) return begun;
  // The first check starts at the first report anyone made.
  double from = until_s;
  if (checked_until_) {
    from = *checked_until_;
  } else {
    for (const auto& path : paths_) {
      if (!path.empty()) from = std::min(from, path.front().t_s);
    }
  }
  std::set<std::pair<int, int>> touching;
  for (std::size_t i = 0; i < paths_.size(); ++i) {
    for (std::size_t j = i + 1; j < paths_.size(); ++j) {
      // Both paths are straight between the instants either robot reported.
      std::vector<double> instants{from, until_s};
      for (const std::size_t k : {i, j}) {
        for (const auto& p : paths_[k]) {
          if (p.t_s > from && p.t_s < until_s) instants.push_back(p.t_s);
        }
      }
      std::sort(instants.begin(), instants.end());
      std::optional<Contact> closest;
      for (std::size_t k = 0; k + 1 < instants.size(); ++k) {
        Vec2 a0, a1, b0, b1;
        // A robot exists from its first report on: start the piece there.
        const double t0 = std::max({instants[k], paths_[i].empty() ? until_s : paths_[i].front().t_s,
                                    paths_[j].empty() ? until_s : paths_[j].front().t_s});
        const double t1 = instants[k + 1];
        if (t0 > t1) continue;
        if (!position_at(i, t0, a0) || !position_at(j, t0, b0) || !position_at(i, t1, a1) || !position_at(j, t1, b1)) {
          continue;
        }
        const auto [f, distance] = closest_approach_at(a0, a1, b0, b1);
        const Contact here{static_cast<int>(i), static_cast<int>(j), t0 + f * (t1 - t0), distance,
                           a0 + f * (a1 - a0), b0 + f * (b1 - b0)};
        if (distance < closest_.distance) closest_ = here;
        if (distance < touch_ && (!closest || distance < closest->distance)) closest = here;
      }
      if (!closest) continue;
      const auto pair = std::make_pair(static_cast<int>(i), static_cast<int>(j));
      touching.insert(pair);
      if (!touching_.count(pair)) {
        ++contacts_;
        begun.push_back(*closest);
      }
    }
  }
  touching_.swap(touching);
  checked_until_ = until_s;
  // Keep of each path what later checks need: the last report before the check, and after.
  for (auto& path : paths_) {
    const auto after = std::upper_bound(path.begin(), path.end(), until_s,
                                        [](double time, const TimedPosition& p) { return time < p.t_s; });
    if (after - path.begin() > 1) path.erase(path.begin(), after - 1);
  }
  return begun;
}

}  // namespace swarm
