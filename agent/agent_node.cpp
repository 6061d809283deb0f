#include "agent/agent_node.hpp"
#include "common/progress_ticker.hpp"
#include "common/discovery_timing.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <stdexcept>
#include <type_traits>

#include "idl/proto/snapshot_codec.hpp"
#include "common/clock_seconds.hpp"

namespace swarm {

AgentNode::AgentNode(const MissionConfig& mission, RobotId id, AgentNodeOptions options)
    : mission_(mission),
      self_(id),
      options_(options),
      core_(mission, id),
      limits_(dds::limits_of(mission, static_cast<std::uint32_t>(core_.coverage().cell_count()))),
      sensing_inbox_(waker_),
      state_inbox_(waker_),
      coverage_inbox_(waker_),
      relay_inbox_(waker_),
      targets_inbox_(waker_),
      snapshot_inbox_(waker_),
      peer_watch_(mission.robots.count, &waker_, true),
      estop_inbox_(waker_),
      endpoint_plan_(dds::endpoint_plan_for(mission.robots.count, mission.clock.wall(), mission.lockstep.coverage_relay)),
      participant_(mission.lockstep.domain_id, agent_participant_name(id), dds::agent_participant_id(id),
                   mission_participants(mission.robots.count), &roster_,
                   endpoint_plan_.empty() ? nullptr : &endpoint_plan_),
      // On the wall clock the robot's sensing may come from its bridge instead of the world.
      sensing_binding_(mission.clock.wall() ? dds::WriterBinding::Speaker::kWorldOrBridge
                                            : dds::WriterBinding::Speaker::kWorld,
                       mission.robots.count),
      relay_binding_(dds::WriterBinding::Speaker::kWorld, mission.robots.count) {
  using namespace swarm_dds;
  sensing_reader_ = participant_.reader(participant_.topic<SensingPubSubType>(dds::sensing_topic(id)), "world_reader",
                                        &sensing_inbox_);
  auto* state_topic = participant_.topic<RobotStatePubSubType>(dds::kRobotStateTopic);
  auto* coverage_topic = participant_.topic<CoveragePubSubType>(dds::kCoverageTopic);
  // In wall-clock mode the robot_state leases are the membership (run_wall).
  state_reader_ = participant_.reader(state_topic, dds::alive_reader_profile(mission.robots.count),
                                      mission.clock.wall() ? static_cast<eprosima::fastdds::dds::DataReaderListener*>(&peer_watch_)
                                                           : &state_inbox_);
  // With the relay the peers' deltas come from the world, bundled (relay_deltas there).
  coverage_reader_ =
      mission.lockstep.coverage_relay
          ? participant_.reader(participant_.topic<CoverageBundlePubSubType>(dds::kCoverageRelayTopic), "world_reader",
                                &relay_inbox_)
          : participant_.reader(coverage_topic, "agent_reader", &coverage_inbox_);
  auto* targets_topic = participant_.topic<TargetReportPubSubType>(dds::kTargetsTopic);
  targets_reader_ = participant_.reader(targets_topic, "agent_reader", &targets_inbox_);
  targets_writer_ = participant_.writer(targets_topic, "agent_writer");
  state_writer_ = participant_.writer(state_topic, dds::alive_writer_profile(mission.robots.count));
  coverage_writer_ = participant_.writer(coverage_topic, "agent_writer");
  if (mission.clock.wall()) {
    participant_.reader(participant_.topic<swarm_dds::EStopPubSubType>(dds::kEStopTopic), "estop_reader", &estop_inbox_);
  }
  // Made now, not once the peers are matched: an endpoint made after the participant's
  // first announcement goes out in a later one, and at 200 agents the world matched
  // 198 of such late command writers in 15 min (docs/hosts.md). Readiness is a sample.
  command_writer_ = participant_.writer(participant_.topic<CommandPubSubType>(dds::kCommandTopic), "agent_writer");
  // Snapshot endpoints come when needed (every endpoint costs discovery traffic with each
  // peer): the writer at the first hand-over, the reader when this agent rejoins.
  participant_.enable();  // with static discovery: announced once, with all of the above
}

AgentNode::~AgentNode() {
  liveliness_running_ = false;
  if (liveliness_thread_.joinable()) liveliness_thread_.join();
}

void AgentNode::start_liveliness() {
  if (!liveliness_thread_.joinable()) liveliness_thread_ = std::thread([this] { assert_liveliness_loop(); });
}

void AgentNode::assert_liveliness_loop() {
  // The robot_state writer carries the robot's liveliness (MANUAL_BY_TOPIC, 1 s lease
  // up to 119 robots, profile dds::alive_writer_profile): asserted every 500 ms while the
  // process lives, so a killed or stopped process stops and its peers see the lease
  // expire within 1 s. Each assertion reaches every peer (N^2 messages per period, at 30
  // robots about a sixth of all wake-ups per step at 400 ms); 500 ms still leaves 500 ms
  // for a late wake-up of this thread. The data writers carry no lease: in Fast DDS
  // 2.9.1 a lease costs timer work for every sample.
  const auto period = std::chrono::duration_cast<std::chrono::milliseconds>(
      std::chrono::duration<double>(robot_liveliness_for(mission_.robots.count).assert_s));
  while (liveliness_running_) {
    state_writer_->assert_liveliness();
    std::this_thread::sleep_for(period);
  }
}

void AgentNode::drain_sensing(std::vector<double>* arrived_s) {
  for (const auto& writer : sensing_inbox_.drain_gone()) sensing_binding_.release(writer);  // a restarted world
  for (auto& s : sensing_inbox_.drain()) {
    if (const std::string why = sensing_binding_.claim(s.writer, self_); !why.empty()) {
      reject("sensing", "not from the world's writer: " + why);
      continue;
    }
    pending_sensing_.push_back(std::move(s.sample));
    if (arrived_s) arrived_s->push_back(s.arrived_s);
  }
}

bool AgentNode::dropped_since(Step k, RobotId peer) const {
  // The world went on without this agent's command for step k (it timed out) and
  // declared `peer` gone: its frame of a later step no longer lists it.
  if (declared_dead_after(k)) return true;
  for (const auto& s : pending_sensing_) {
    if (s.step() <= k || s.phase() != static_cast<uint8_t>(dds::Phase::kRunning)) continue;
    const auto& live = s.live_robots();
    if (std::find(live.begin(), live.end(), peer) == live.end()) return true;
  }
  return false;
}

bool AgentNode::declared_dead_after(Step k) const {
  // Stopped at step k and declared dead meanwhile: the world's notice is queued, and
  // this incarnation waits for no peer any more. Its peers' samples of step k may never
  // come (they left their KEEP_LAST history while it was stopped, or Fast DDS dropped
  // them with the peers' participants on resume, when their leases had run out): it
  // would wait world_timeout_s (120 s) in exchange(k) before it read the notice, ended
  // and let a new process rejoin.
  return std::any_of(pending_sensing_.begin(), pending_sensing_.end(), [&](const swarm_dds::Sensing& s) {
    return s.step() > k && s.phase() == static_cast<uint8_t>(dds::Phase::kDeclaredDead);
  });
}

bool AgentNode::left_behind() {
  // In lockstep a peer is at most one step ahead of the world's latest frame: peers'
  // samples more than two exchanges beyond it (deferred) mean that the world went on
  // without this robot, which it does only once it declared the robot dead (here: while
  // its process was stopped). The world's notice usually follows, but when the world had
  // dropped this participant by lease before it wrote the notice, it may never reach
  // this old reader (seen: 20 s without it in wait_sensing, peers' deltas 15 000 steps
  // ahead, robot never taken back). Then this incarnation ends as if it had read it.
  if (mission_.clock.wall() || (deferred_deltas_.empty() && deferred_targets_.empty())) {
    behind_since_.reset();
    return false;
  }
  if (!behind_since_) behind_since_ = Clock::now();
  return Clock::now() - *behind_since_ >= kLeftBehindFor;
}

std::optional<swarm_dds::Sensing> AgentNode::wait_sensing(std::optional<Step> after) {
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.world_timeout_s));
  while (!stop_requested_) {
    const auto seen = waker_.generation();
    drain_sensing();
    drain_peers();
    // Oldest frame newer than the last one handled.
    auto best = pending_sensing_.end();
    for (auto it = pending_sensing_.begin(); it != pending_sensing_.end(); ++it) {
      if (after && it->step() <= *after) continue;
      if (best == pending_sensing_.end() || it->step() < best->step()) best = it;
    }
    if (best != pending_sensing_.end()) {
      ready_announced_at_.reset();  // the world started: it had this agent's word
      behind_since_.reset();
      swarm_dds::Sensing out = *best;
      pending_sensing_.erase(std::remove_if(pending_sensing_.begin(), pending_sensing_.end(),
                                            [&](const swarm_dds::Sensing& s) { return s.step() <= out.step(); }),
                             pending_sensing_.end());
      return out;
    }
    if (left_behind()) {
      spdlog::info("agent {}: the world went on without robot {} (peers' samples beyond step {}, no frame after step "
                   "{}): declared dead; this process ends for a new one to rejoin",
                   self_, self_, sample_horizon(), stats_.last_step);
      stats_.declared_dead = true;
      stats_.run_ended = true;
      return std::nullopt;
    }
    if (ready_announced_at_ && Clock::now() - *ready_announced_at_ >= dds::kReadyRepeatPeriod) announce_ready();
    if (!waker_.wait_after(seen, deadline) && Clock::now() >= deadline) {
      throw std::runtime_error("no sensing from the world for " + std::to_string(options_.world_timeout_s) + " s");
    }
  }
  return std::nullopt;
}

namespace {

/// The robot a sample speaks for, and its step.
std::pair<int, Step> origin(const PeerState& s) { return {static_cast<int>(s.robot), s.step}; }
std::pair<int, Step> origin(const CoverageDelta& d) { return {static_cast<int>(d.robot), d.step}; }
std::pair<int, Step> origin(const TargetReport& r) { return {static_cast<int>(r.reporter), r.step}; }

}  // namespace

std::uint64_t AgentNode::rejected_so_far() const {
  return static_cast<std::uint64_t>(stats_.rejected_samples) + dds::undecodable_payloads().load();
}

void AgentNode::reject(const char* topic, const std::string& why) {
  ++stats_.rejected_samples;
  spdlog::warn("agent {}: rejected a {} sample: {}", self_, topic, why);
}

Step AgentNode::sample_horizon() const {
  // In lockstep a peer is at most one step ahead of the world's latest frame; a sample
  // more than two exchanges ahead waits until this agent has caught up (it was stopped,
  // and its peers' samples came first), and is rejected if it never does (a forged
  // step): at the end of the run, or when too many wait.
  Step world_step = stats_.last_step;
  for (const auto& s : pending_sensing_) world_step = std::max<Step>(world_step, s.step());
  // Wall-clock mode: steps are each robot's own count, with no common horizon.
  return mission_.clock.wall() ? std::numeric_limits<Step>::max()
                               : world_step + 2 * static_cast<Step>(mission_.exchange_period()) + 1;
}

template <class Value, class Handle>
void AgentNode::replay_deferred(DeferredSamples<Value>& deferred, const char* topic, Handle handle) {
  deferred.release_up_to(
      sample_horizon(),
      [&](const Value& value) {
        if constexpr (std::is_invocable_v<Handle, const Value&, double>) {
          handle(value, steady_now_s());
        } else {
          handle(value);
        }
      },
      [&](const std::string& why) { reject(topic, why); });
}

template <class Sample, class Value, class Handle>
void AgentNode::drain_valid(dds::Inbox<Sample>& inbox, DeferredSamples<Value>& deferred, dds::WriterBinding& binding,
                            const char* topic, Handle handle) {
  replay_deferred(deferred, topic, handle);
  for (const auto& writer : inbox.drain_gone()) binding.release(writer);
  take_valid(inbox.drain(), deferred, &binding, topic, handle);
}

template <class Sample, class Value, class Handle>
void AgentNode::take_valid(std::vector<dds::Received<Sample>> samples, DeferredSamples<Value>& deferred,
                           dds::WriterBinding* binding, const char* topic, Handle handle) {
  const Step horizon = sample_horizon();
  for (const auto& received : samples) {
    auto checked = dds::from_sample(received.sample, limits_);
    if (!checked.value) {
      reject(topic, checked.error);
      continue;
    }
    const auto [robot, step] = origin(*checked.value);
    if (const std::string why = binding ? binding->claim(received.writer, robot) : ""; !why.empty()) {
      reject(topic, why);
      continue;
    }
    if (step > horizon) {
      if (const std::string why = deferred.hold(*checked.value, robot, step, horizon); !why.empty()) reject(topic, why);
      continue;
    }
    if constexpr (std::is_invocable_v<Handle, const Value&, double>) {
      handle(*checked.value, received.arrived_s);
    } else {
      handle(*checked.value);
    }
  }
}

void AgentNode::reject_deferred() {
  deferred_states_.refuse_all(stats_.last_step, [&](const std::string& why) { reject("robot_state", why); });
  deferred_targets_.refuse_all(stats_.last_step, [&](const std::string& why) { reject("targets", why); });
  deferred_deltas_.refuse_all(stats_.last_step, [&](const std::string& why) { reject("coverage", why); });
}

bool AgentNode::stale_claim(const char* topic, RobotId robot, Step step) {
  const auto since = core_.dead_at(robot, step);
  if (!since) return false;
  reject(topic, "robot " + std::to_string(robot) + " claims step " + std::to_string(step) + ", but it was dead then (from step " +
                    std::to_string(*since));
  return true;
}

void AgentNode::drain_peers() {
  drain_valid(state_inbox_, deferred_states_, state_binding_, "robot_state", [&](const PeerState& state) {
    if (state.step == 0) initial_states_[state.robot] = state;
  });
  drain_valid(targets_inbox_, deferred_targets_, targets_binding_, "targets", [&](const TargetReport& report) {
    if (stale_claim("targets", report.reporter, report.step)) return;
    if (core_.merge_target(report)) {
      spdlog::debug("agent {}: target {} reported by robot {}", self_, report.target, report.reporter);
    }
  });
  auto merge_delta = [&](const CoverageDelta& delta) {
    if (delta.robot == self_) return;  // our own delta, already counted
    if (stale_claim("coverage", delta.robot, delta.step)) return;
    core_.merge(delta);
    if (missed_peers_.erase(delta.robot) > 0) {
      resync_due_ = true;
      spdlog::info("agent {}: robot {} is heard from again (its delta of step {}): full counters at the next exchange",
                   self_, delta.robot, delta.step);
    }
    Step& latest = peer_delta_step_[delta.robot];
    latest = std::max(latest, delta.step);
  };
  if (mission_.lockstep.coverage_relay) {
    replay_deferred(deferred_deltas_, "coverage", merge_delta);
    take_valid(drain_relay(), deferred_deltas_, nullptr, "coverage", merge_delta);
  } else {
    drain_valid(coverage_inbox_, deferred_deltas_, coverage_binding_, "coverage", merge_delta);
  }
}

std::vector<dds::Received<swarm_dds::Coverage>> AgentNode::drain_relay() {
  std::vector<dds::Received<swarm_dds::Coverage>> deltas;
  for (const auto& writer : relay_inbox_.drain_gone()) relay_binding_.release(writer);  // a restarted world
  for (auto& bundle : relay_inbox_.drain()) {
    if (const std::string why = relay_binding_.claim(bundle.writer, self_); !why.empty()) {
      reject("coverage_relay", "not from the world's writer: " + why);
      continue;
    }
    relay_step_ = std::max<Step>(relay_step_.value_or(0), bundle.sample.step());
    for (auto& delta : bundle.sample.deltas()) {
      deltas.push_back(dds::Received<swarm_dds::Coverage>{std::move(delta), bundle.writer, bundle.source_time_s,
                                                          bundle.arrived_s});
    }
  }
  return deltas;
}

// Wall-clock mode (run_wall, agent/agent_node_wall.cpp); here beside drain_valid.
void AgentNode::drain_peers_wall() {
  const double now = steady_now_s();
  // The watch checked which writer speaks for which robot.
  for (const dds::Announcement& a : peer_watch_.drain()) {
    swarm_dds::RobotState sample;
    sample.robot_id(static_cast<std::uint16_t>(a.robot));
    sample.step(a.step);
    sample.x(a.x);
    sample.y(a.y);
    sample.theta(a.theta);
    sample.mode(a.mode);
    auto checked = dds::from_sample(sample, limits_);
    if (!checked.value) {
      reject("robot_state", checked.error);
      continue;
    }
    if (checked.value->robot == self_) continue;
    initial_states_[checked.value->robot] = *checked.value;
    if (core_.partitioned()) {
      try {
        core_.take_in(*checked.value);
      } catch (const std::invalid_argument& e) {
        reject("robot_state", e.what());
      }
    }
  }
  drain_valid(targets_inbox_, deferred_targets_, targets_binding_, "targets", [&](const TargetReport& report) {
    core_.merge_target(report);
  });
  drain_valid(coverage_inbox_, deferred_deltas_, coverage_binding_, "coverage",
              [&](const CoverageDelta& delta, double arrived_s) {
                if (delta.robot == self_) return;  // our own delta, already counted
                if (!delta_link_->receive(delta, arrived_s)) ++stats_.link_dropped;
              });
  // Merged whenever they come, in any order, duplicated or not: counters only rise (max).
  for (const CoverageDelta& delta : delta_link_->deliver(now)) core_.merge(delta);
}

template <class Missing>
bool AgentNode::wait_peers(Missing missing, double timeout_s) {
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  while (!stop_requested_) {
    const auto seen = waker_.generation();
    drain_sensing();
    drain_peers();
    const std::size_t still_missing = missing();
    // Left behind: wait_sensing ends this incarnation next.
    if (still_missing == 0 || left_behind()) return true;
    // Each missing peer sends at least one sample: sleep until that many came.
    if (!waker_.wait_after(seen, deadline, still_missing) && Clock::now() >= deadline) {
      drain_peers();
      return missing() == 0;
    }
  }
  return false;
}

void AgentNode::wait_for_peers_matched() {
  // The world's sensing writer and command reader and every robot's state, coverage and
  // targets endpoints (ours included) must be matched before this agent says it is ready:
  // the world starts step 0 only when every agent said so, so no agent then waits for a
  // peer it has not discovered.
  const int n = mission_.robots.count;
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.world_timeout_s));
  // With the relay only the world reads this agent's deltas, and writes all of them.
  const int coverage_peers = mission_.lockstep.coverage_relay ? 1 : n;
  auto matched = [&] {
    return dds::matched_writers(sensing_reader_) >= 1 && dds::matched_writers(state_reader_) >= n &&
           dds::matched_writers(coverage_reader_) >= coverage_peers && dds::matched_readers(state_writer_) >= n &&
           dds::matched_readers(coverage_writer_) >= coverage_peers && dds::matched_writers(targets_reader_) >= n &&
           dds::matched_readers(targets_writer_) >= n && dds::matched_readers(command_writer_) >= 1;
  };
  auto report = [&] {
    const auto of_n = [&](int count, const char* what) {
      return std::to_string(count) + "/" + std::to_string(n) + " " + what;
    };
    const auto of_coverage = [&](int count, const char* what) {
      return std::to_string(count) + "/" + std::to_string(coverage_peers) + " " + what;
    };
    return of_coverage(dds::matched_writers(coverage_reader_), "coverage writers") + " matched; " +
           of_coverage(dds::matched_readers(coverage_writer_), "coverage readers") + ", " +
           of_n(dds::matched_writers(state_reader_), "robot_state writers") + ", " +
           of_n(dds::matched_readers(state_writer_), "robot_state readers") + ", " +
           of_n(dds::matched_writers(targets_reader_), "targets writers") + ", " +
           of_n(dds::matched_readers(targets_writer_), "targets readers") + ", " +
           std::to_string(dds::matched_writers(sensing_reader_)) + "/1 sensing writer, " +
           std::to_string(dds::matched_readers(command_writer_)) + "/1 command reader";
  };
  std::vector<std::string> peers{kWorldParticipantName};
  for (int i = 0; i < n; ++i) {
    if (i != static_cast<int>(self_)) peers.push_back(agent_participant_name(i));
  }
  // A long discovery (hundreds of processes on a few cores) says what it still lacks.
  ProgressTicker progress(kDiscoveryProgressPeriod);
  while (!matched() && !stop_requested_) {
    const auto now = Clock::now();
    if (now > deadline) throw std::runtime_error("discovery timed out: " + report());
    if (const auto asked = participant_.mend_discovery(peers); !asked.empty()) {
      spdlog::info("agent {}: discovery stalled: asked {} participants it lacks (first {}) to announce anew", self_,
                   asked.size(), asked.front());
    }
    if (progress.due(now)) {
      const auto unknown = roster_.unknown_of(peers);
      std::string unknown_text;
      for (std::size_t i = 0; i < unknown.size() && i < 8; ++i) unknown_text += " " + unknown[i];
      if (unknown.size() > 8) unknown_text += " ...";
      spdlog::warn("agent {}: still discovering after {:.0f} s: {}; {} of {} participants known{}{}, {} dropped by "
                   "lease so far",
                   self_, progress.elapsed_s(now), report(), peers.size() - unknown.size(),
                   peers.size(), unknown.empty() ? "" : ", not:", unknown_text, roster_.dropped_by_lease());
    }
    // Seven statuses, each behind a lock of Fast DDS: with 200 agents polling every 10 ms
    // they took a tenth of the CPU that discovery needed.
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (stop_requested_) return;
  participant_.discovery_complete();
  announce_ready();
  spdlog::debug("agent {}: matched all peers, told the world", self_);
}

void AgentNode::announce_ready() {
  swarm_dds::Command ready = dds::ready_announcement(self_);
  if (!command_writer_->write(&ready)) throw std::runtime_error("the ready announcement could not be written");
  ready_announced_at_ = Clock::now();
}

void AgentNode::exchange(Step k, const std::vector<RobotId>& live) {
  swarm_dds::Coverage delta = dds::to_sample(core_.take_delta(resync_due_));
  resync_due_ = false;
  dds::write_or_throw(coverage_writer_, delta, "the coverage delta of step " + std::to_string(k));
  auto missing = [&](RobotId p) {
    if (p == self_ || dropped_since(k, p)) return false;
    auto it = peer_delta_step_.find(p);
    return it == peer_delta_step_.end() || it->second < k;
  };
  // Peers' samples are reliable and transient-local: by default wait for them as long as
  // for the world, so a slow peer delays the step instead of splitting the replicas.
  const double timeout_s =
      mission_.lockstep.peer_timeout_ms > 0 ? mission_.lockstep.peer_timeout_ms / 1000.0 : options_.world_timeout_s;
  const auto peers_missing = [&] { return std::count_if(live.begin(), live.end(), missing); };
  // With the relay one bundle brings every delta the world got in time (one sample to
  // wait for); the peers missing from it are missed as after a timeout.
  const bool complete =
      mission_.lockstep.coverage_relay
          ? wait_peers([&] { return (relay_step_ && *relay_step_ >= k) || declared_dead_after(k) ? 0 : 1; }, timeout_s) &&
                peers_missing() == 0
          : wait_peers(peers_missing, timeout_s);
  if (complete || stop_requested_) return;
  ++stats_.peer_wait_timeouts;
  std::string who;
  for (RobotId p : live) {
    if (!missing(p)) continue;
    missed_peers_.insert(p);
    who += " " + std::to_string(p);
  }
  spdlog::warn("agent {}: step {}: went on without the coverage deltas of robots{}", self_, k, who);
}

AgentNodeStats AgentNode::run() {
  AgentNodeStats stats = mission_.clock.wall() ? run_wall() : run_lockstep();
  stats.samples_taken = {{dds::sensing_topic(static_cast<int>(self_)), sensing_inbox_.taken()},
                         {dds::kRobotStateTopic, mission_.clock.wall() ? peer_watch_.taken() : state_inbox_.taken()},
                         {dds::kCoverageTopic, coverage_inbox_.taken()},
                         {dds::kCoverageRelayTopic, relay_inbox_.taken()},
                         {dds::kTargetsTopic, targets_inbox_.taken()},
                         {dds::kSnapshotTopic, snapshot_inbox_.taken()}};
  stats.bytes_taken = {{dds::sensing_topic(static_cast<int>(self_)), sensing_inbox_.bytes_taken()},
                       {dds::kCoverageTopic, coverage_inbox_.bytes_taken()},
                       {dds::kCoverageRelayTopic, relay_inbox_.bytes_taken()}};
  return stats;
}

AgentNodeStats AgentNode::run_lockstep() {
  std::optional<Step> last;
  if (options_.rejoin) {
    std::optional<Step> back = mission_.rejoin_of(self_);
    if (!back) back = ask_to_return();  // not scheduled: the world decides
    if (!back) throw std::runtime_error("the world did not take robot " + std::to_string(self_) + " back");
    spdlog::info("agent {}: rejoins at step {}", self_, *back);
    start_liveliness();
    last = rejoin(*back);
  } else {
    wait_for_peers_matched();
  }
  const auto taken_now = [&] {
    return sensing_inbox_.taken() + state_inbox_.taken() + coverage_inbox_.taken() + relay_inbox_.taken() +
           targets_inbox_.taken() + snapshot_inbox_.taken();
  };
  std::optional<dds::ProcessUsage> usage_at_start;  // at the first frame
  std::uint64_t taken_at_start = 0;
  while (!stop_requested_) {
    auto sample = wait_sensing(last);
    if (!sample) break;
    if (!usage_at_start) {
      usage_at_start = dds::ProcessUsage::now();
      taken_at_start = taken_now() - 1;  // this frame's
    }
    auto checked = dds::from_sample(*sample, limits_);
    if (!checked.value || sample->robot_id() != self_) {
      reject("sensing", checked.value ? "it is for robot " + std::to_string(sample->robot_id()) : checked.error);
      continue;
    }
    const Step k = sample->step();
    if (k == 0 || !last) spdlog::debug("agent {}: first sensing, step {}", self_, k);
    last = k;
    if (sample->phase() == static_cast<uint8_t>(dds::Phase::kDeclaredDead)) {
      // Stopped and declared dead meanwhile: this incarnation is over, and nothing of it
      // may reach the others any more. A new process takes over and rejoins
      // (kExitToRejoin): the launcher starts it with --rejoin.
      spdlog::info("agent {}: the world declared robot {} dead; this process ends for a new one to rejoin", self_,
                   self_);
      stats_.declared_dead = true;
      stats_.run_ended = true;
      break;
    }
    if (sample->phase() != static_cast<uint8_t>(dds::Phase::kRunning)) {
      stats_.world_finished = sample->phase() == static_cast<uint8_t>(dds::Phase::kFinished);
      stats_.run_ended = true;
      stats_.steps_usage = dds::steps_usage(*usage_at_start, dds::ProcessUsage::now());
      stats_.steps_usage["steps_samples_taken"] = static_cast<double>(taken_now() - taken_at_start);
      drain_peers();
      reject_deferred();
      // Tells the world this agent read the end of the run (a command for the final
      // step, with no motion), so that the world need not wait for acknowledgements.
      swarm_dds::Command goodbye = dds::to_sample(self_, k, VelocityCommand{});
      goodbye.rejected_samples(rejected_so_far());
      dds::write_or_throw(command_writer_, goodbye, "the last command");
      break;
    }
    const auto& [frame, live] = *checked.value;
    core_.observe(frame);
    core_.set_live(live);
    stats_.last_step = k;
    for (const auto& report : core_.take_target_reports()) {
      swarm_dds::TargetReport r = dds::to_sample(report);
      dds::write_or_throw(targets_writer_, r, "a target report");
      spdlog::info("agent {}: target {} seen at ({:.2f}, {:.2f}) at step {}", self_, report.target, report.position.x(),
                   report.position.y(), k);
    }

    if (!core_.partitioned()) {
      // The lease from step 0 on, when the world starts to count on it, and not while the
      // processes discover each other: every assertion goes to every robot_state reader,
      // the N - 1 peers' too (200 agents: 40 % of all datagrams then, docs/hosts.md).
      start_liveliness();
      swarm_dds::RobotState own = dds::to_sample(core_.state());
      if (!state_writer_->write(&own)) spdlog::error("agent {}: robot_state write failed", self_);
      spdlog::debug("agent {}: wrote initial state", self_);
      const bool complete = wait_peers([&] {
        return std::count_if(live.begin(), live.end(),
                             [&](RobotId p) { return initial_states_.count(p) == 0 && !dropped_since(k, p); });
      }, options_.world_timeout_s);
      if (stop_requested_) break;
      if (!complete) {
        ++stats_.peer_wait_timeouts;
        std::string missing;
        for (RobotId p : live) {
          if (initial_states_.count(p) == 0) missing += " " + std::to_string(p);
        }
        throw std::runtime_error("initial states missing from robots" + missing + " after " +
                                 std::to_string(options_.world_timeout_s) + " s");
      }
      std::vector<PeerState> states;
      for (RobotId p : live) {
        if (auto it = initial_states_.find(p); it != initial_states_.end()) states.push_back(it->second);
      }
      core_.partition(states);
      // Peers' states matter to a lockstep agent at step 0 only (the world's frames say who
      // is alive), but every peer's liveliness assertion reaches every matched reader:
      // N^2 messages twice a second, which at 100 robots cost more than the steps
      // themselves (docs/results.md "Lockstep speed"). The world's reader keeps the leases.
      participant_.delete_reader(state_reader_);
      state_reader_ = nullptr;
    }

    if (core_.exchange_due(k)) exchange(k, live);

    const ControllerOutput out = core_.decide();
    hand_over_snapshots(k, live, sample->joining());
    swarm_dds::Command command = dds::to_sample(self_, k, out.command);
    command.rejected_samples(rejected_so_far());
    command.replica_digest(core_.coverage().digest());
    dds::write_or_throw(command_writer_, command, "the command of step " + std::to_string(k));
  }
  return stats_;
}

}  // namespace swarm
