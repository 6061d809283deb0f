#pragma once
/// A simulated radio for the wall-clock mode (LinkSpec): each sample a receiver gets is
/// dropped with probability loss_pct / 100 and otherwise held back latency_ms. Seeded, so
/// which samples a run loses follows from the scenario seed and the receiver's stream
/// (the arrival times, and so the run, still depend on the machine). Pure: no clock of its
/// own, the caller passes the time.
#include <deque>
#include <random>
#include <utility>
#include <vector>

#include "common/mission.hpp"
#include "common/rng.hpp"

namespace swarm {

template <class Value>
class LinkModel {
 public:
  /// @param stream the receiver's random stream id (a robot id, or kWorldStream)
  LinkModel(const LinkSpec& spec, std::uint64_t seed, std::uint64_t stream)
      : loss_(spec.loss_pct / 100.0), latency_s_(spec.latency_ms / 1000.0), rng_(make_stream(seed, stream ^ kLinkSalt)) {}

  /// A sample that arrived at `now_s` (s, any monotonic clock): dropped (false, counted)
  /// or queued for delivery at now_s + latency.
  bool receive(Value value, double now_s) {
    if (loss_ > 0.0 && std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < loss_) {
      ++dropped_;
      return false;
    }
    queue_.emplace_back(now_s + latency_s_, std::move(value));
    return true;
  }
  /// The samples due by `now_s`, in arrival order.
  std::vector<Value> deliver(double now_s) {
    std::vector<Value> out;
    while (!queue_.empty() && queue_.front().first <= now_s) {
      out.push_back(std::move(queue_.front().second));
      queue_.pop_front();
    }
    return out;
  }
  std::uint64_t dropped() const { return dropped_; }

 private:
  /// Keeps the link's draws apart from the robot's own stream.
  static constexpr std::uint64_t kLinkSalt = 0x4C494E4B00000000ULL;
  double loss_;
  double latency_s_;
  RandomStream rng_;
  std::deque<std::pair<double, Value>> queue_;
  std::uint64_t dropped_ = 0;
};

}  // namespace swarm
