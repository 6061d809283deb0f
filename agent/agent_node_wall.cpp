// The agent's wall-clock loop (clock { mode: WALL }): the robot's own rate, the newest
// sensing, no waiting for peers. The lockstep loop is AgentNode::run_lockstep; the two
// differ only in how a step is triggered and when deltas are merged. The rule by which
// agents whose replicas differ still share the field is docs/coordination.md.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <thread>

#include "agent/agent_node.hpp"
#include "common/clock_seconds.hpp"

namespace swarm {
namespace {

/// Every this many deltas carries the sender's full counters, so a delta lost for good
/// (the simulated link drops it at the receiver, where DDS cannot repair it) is made up
/// within this many exchanges.
constexpr std::int64_t kFullDeltaEvery = 4;
/// Frames kept to observe before the newest (a period seldom brings more than two).
constexpr std::size_t kMaxPassedFrames = 64;

/// The union of two lists of (cell, count), cells increasing, with the higher count of a
/// cell in both.
std::vector<std::pair<CellIndex, std::uint16_t>> merged_counts(const std::vector<std::pair<CellIndex, std::uint16_t>>& a,
                                                               const std::vector<std::pair<CellIndex, std::uint16_t>>& b) {
  std::vector<std::pair<CellIndex, std::uint16_t>> out;
  out.reserve(a.size() + b.size());
  std::size_t i = 0, j = 0;
  while (i < a.size() || j < b.size()) {
    if (j == b.size() || (i < a.size() && a[i].first < b[j].first)) {
      out.push_back(a[i++]);
    } else if (i == a.size() || b[j].first < a[i].first) {
      out.push_back(b[j++]);
    } else {
      out.emplace_back(a[i].first, std::max(a[i].second, b[j].second));
      ++i;
      ++j;
    }
  }
  return out;
}

}  // namespace

void AgentNode::write_command(Step k, const VelocityCommand& command) {
  swarm_dds::Command sample = dds::to_sample(self_, k, command);
  sample.rejected_samples(rejected_so_far());
  sample.replica_digest(core_.coverage().digest());
  if (!command_writer_->write(&sample)) spdlog::error("agent {}: command write failed", self_);
}

void AgentNode::take_newest_sensing() {
  const double now = seconds_of(Clock::now());
  // Frames queued before (none on the wall clock, which drains only here) count as come now.
  const std::size_t queued_before = pending_sensing_.size();
  std::vector<double> arrived_s;
  drain_sensing(&arrived_s);
  std::vector<swarm_dds::Sensing> due;
  for (std::size_t i = 0; i < pending_sensing_.size(); ++i) {
    auto& s = pending_sensing_[i];
    const double came_s = i < queued_before ? now : arrived_s[i - queued_before];
    // The end of the run is a control message, not a measurement: the simulated radio
    // does not drop it. The link delays a frame from when it came, not from this period.
    if (s.phase() != static_cast<std::uint8_t>(dds::Phase::kRunning)) {
      due.push_back(std::move(s));
    } else {
      sensing_link_->receive(std::move(s), came_s);
    }
  }
  pending_sensing_.clear();
  for (auto& s : sensing_link_->deliver(now)) due.push_back(std::move(s));
  for (auto& s : due) {
    // A frame of the end of the run is taken whatever its step (a restarted world counts anew).
    const bool ending = s.phase() != static_cast<std::uint8_t>(dds::Phase::kRunning);
    if (newest_sensing_ && s.step() <= newest_sensing_->step() && !ending) continue;
    // Frames older than the newest are still observed, in order: the robot's path runs
    // through them (its coverage), though it acts on the newest only.
    if (newest_sensing_ && !ending && newest_sensing_->phase() == static_cast<std::uint8_t>(dds::Phase::kRunning)) {
      passed_sensing_.push_back(std::move(*newest_sensing_));
      // While the agent does not observe (an e-stop), only the latest frames matter: a gap
      // then counts as one (the robot held still).
      if (passed_sensing_.size() > kMaxPassedFrames) passed_sensing_.erase(passed_sensing_.begin());
    }
    newest_sensing_ = std::move(s);
    newest_sensing_at_ = Clock::now();
  }
}

std::vector<RobotId> AgentNode::live_by_lease() const {
  const std::set<int> alive = peer_watch_.alive_now();
  std::vector<RobotId> live;
  for (int j = 0; j < mission_.robots.count; ++j) {
    const auto id = static_cast<RobotId>(j);
    if (id == self_ || (core_.site_known()[id] && alive.count(j) > 0)) live.push_back(id);
  }
  return live;
}

AgentNodeStats AgentNode::run_wall() {
  start_liveliness();  // the peers' membership (peer_watch_): from the start
  sensing_link_.emplace(mission_.link, mission_.seed, self_);
  delta_link_.emplace(mission_.link, mission_.seed, self_ + static_cast<std::uint64_t>(mission_.robots.count));
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(mission_.clock.period_s()));
  const auto stale_after =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(mission_.clock.stale_after_s));
  if (!options_.replica_trace.empty()) replica_trace_.emplace(options_.replica_trace, self_);
  const auto started = Clock::now();
  std::optional<Clock::time_point> startup_deadline;
  std::optional<Step> last_observed;
  auto next = Clock::now();
  auto previous_period = next;
  while (!stop_requested_) {
    std::this_thread::sleep_until(next);
    const auto now = Clock::now();
    // This process itself did not run for a while (stopped, starved): the sensing that
    // came meanwhile may still wait in the transport, so a robot is not found lost on it.
    const bool this_process_stalled = now - previous_period > stale_after;
    previous_period = now;
    next += period;
    if (next <= now) {
      ++stats_.late_periods;  // the previous period overran: start afresh, do not catch up
      next = now + period;
    }
    ++stats_.periods;
    take_newest_sensing();
    drain_peers_wall();
    if (replica_trace_) replica_trace_->record(system_now_s(), stats_.last_step, core_.coverage());
    if (!newest_sensing_) {
      if (now - started > std::chrono::duration<double>(options_.world_timeout_s)) {
        throw std::runtime_error("no sensing for " + std::to_string(options_.world_timeout_s) + " s");
      }
      continue;
    }
    const swarm_dds::Sensing& sample = *newest_sensing_;
    const Step k = sample.step();
    if (sample.phase() != static_cast<std::uint8_t>(dds::Phase::kRunning)) {
      stats_.world_finished = sample.phase() == static_cast<std::uint8_t>(dds::Phase::kFinished);
      stats_.run_ended = true;
      write_command(k, VelocityCommand{});  // the world need not wait for this agent
      if (replica_trace_) replica_trace_->finish(system_now_s(), stats_.last_step, core_.coverage());
      break;
    }
    if (now - newest_sensing_at_ > stale_after) {
      // Sensing stopped or comes late: a robot must not move on what it saw long ago.
      ++stats_.stale_periods;
      core_.hold();
      write_command(k, VelocityCommand{});
      if (!this_process_stalled &&
          now - newest_sensing_at_ > std::chrono::duration<double>(mission_.clock.robot_lost_after_s)) {
        // Its bridge or computer died: the robot is lost, and its cells are the others' now.
        spdlog::warn("agent {}: no sensing for {:.1f} s after step {}: the robot is lost, this agent leaves the swarm",
                     self_, std::chrono::duration<double>(now - newest_sensing_at_).count(), k);
        stats_.robot_lost = true;
        break;
      }
      continue;
    }
    for (const auto& received : estop_inbox_.drain()) {
      if (received.sample.stop() != estop_) {
        spdlog::warn("agent {}: e-stop {} at step {}", self_, received.sample.stop() ? "on" : "off", k);
      }
      estop_ = received.sample.stop();
    }
    if (estop_) {
      ++stats_.estop_periods;
      core_.hold();
      passed_sensing_.clear();  // the robot stands: the next frame is where it stood
      write_command(k, VelocityCommand{});
      continue;
    }
    if (last_observed && k <= *last_observed) continue;  // nothing new: the last command stands
    auto checked = dds::from_sample(sample, limits_);
    if (!checked.value || sample.robot_id() != self_) {
      reject("sensing", checked.value ? "it is for robot " + std::to_string(sample.robot_id()) : checked.error);
      newest_sensing_.reset();
      continue;
    }
    for (const auto& passed : passed_sensing_) {
      if (last_observed && passed.step() <= *last_observed) continue;
      auto earlier = dds::from_sample(passed, limits_);
      if (!earlier.value || passed.robot_id() != self_) continue;  // the newest one's check says why
      core_.observe(earlier.value->first);
      last_observed = passed.step();
    }
    passed_sensing_.clear();
    const auto& [frame, world_live] = *checked.value;
    core_.observe(frame);
    last_observed = k;
    stats_.last_step = k;
    for (const auto& report : core_.take_target_reports()) {
      swarm_dds::TargetReport r = dds::to_sample(report);
      if (!targets_writer_->write(&r)) spdlog::error("agent {}: targets write failed", self_);
      spdlog::info("agent {}: target {} seen at ({:.2f}, {:.2f}) at step {}", self_, report.target, report.position.x(),
                   report.position.y(), k);
    }
    if (!core_.partitioned()) {
      if (!startup_deadline) {
        // The start this robot partitions by: announced once, kept for late joiners
        // (robot_state is transient-local).
        swarm_dds::RobotState own = dds::to_sample(core_.state());
        if (!state_writer_->write(&own)) spdlog::error("agent {}: robot_state write failed", self_);
        startup_deadline = now + std::chrono::duration_cast<Clock::duration>(
                                     std::chrono::duration<double>(mission_.clock.startup_s));
      }
      // Everyone heard of, or the deadline: partition (robots heard of later are taken in).
      const bool roster_full = static_cast<int>(initial_states_.size()) + 1 >= mission_.robots.count;
      if (!roster_full && now < *startup_deadline) {
        write_command(k, VelocityCommand{});
        continue;
      }
      std::vector<PeerState> states{core_.state()};
      for (const auto& [id, state] : initial_states_) states.push_back(state);
      core_.partition(states);
      spdlog::info("agent {}: partitioned with the starts of {} robots", self_, states.size());
    }
    const std::vector<RobotId> live = live_by_lease();
    for (RobotId j : live) {
      // A peer back (its lease runs again, or a new process of it) may have missed deltas.
      if (std::find(live_last_.begin(), live_last_.end(), j) == live_last_.end() && !live_last_.empty()) resync_due_ = true;
    }
    if (live != live_last_ && !live_last_.empty()) {
      spdlog::info("agent {}: {} robots alive by their leases at step {}", self_, live.size(), k);
    }
    live_last_ = live;
    core_.set_live(live);
    if (core_.exchange_now()) {
      const bool full = resync_due_ || stats_.deltas_written % kFullDeltaEvery == 0;
      CoverageDelta own = core_.take_delta(full);
      // Each change goes out in two deltas running: a receiver loses it only if it loses both.
      auto sent = own.counts;
      if (!full) own.counts = merged_counts(own.counts, previous_delta_counts_);
      previous_delta_counts_ = std::move(sent);
      swarm_dds::Coverage delta = dds::to_sample(own);
      resync_due_ = false;
      if (!coverage_writer_->write(&delta)) spdlog::error("agent {}: coverage write failed", self_);
      ++stats_.deltas_written;
    }
    write_command(k, core_.decide().command);
    if (replica_trace_) replica_trace_->record(system_now_s(), k, core_.coverage());
  }
  stats_.link_dropped += static_cast<std::int64_t>(sensing_link_->dropped());
  return stats_;
}

}  // namespace swarm
