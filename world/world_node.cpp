#include "world/world_node.hpp"
#include "common/progress_ticker.hpp"
#include "common/discovery_timing.hpp"
#include "common/clock_seconds.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <thread>

namespace swarm {

using Clock = std::chrono::steady_clock;

namespace {
/// How far ahead a command may be kept for its step (the agents' history: 64 samples).
constexpr Step kEarlyCommandSteps = 64;
/// How long a robot's lease must stay expired before the world stops waiting for it (s).
constexpr double kLostGrace = 1.0;
/// The participants' lease (deploy/qos: 3 s) and a margin.
constexpr auto kParticipantLease = std::chrono::milliseconds(3500);
}  // namespace

WorldNode::WorldNode(const MissionConfig& mission, WorldNodeOptions options)
    : mission_(mission),
      options_(std::move(options)),
      sim_(mission),
      limits_(dds::limits_of(mission, static_cast<std::uint32_t>(sim_.grid().cell_count()))),
      commands_inbox_(waker_),
      deltas_inbox_(waker_),
      estop_inbox_(waker_),
      liveliness_watch_(mission.robots.count, &waker_),
      endpoint_plan_(dds::endpoint_plan_for(mission.robots.count, mission.clock.wall(), mission.lockstep.coverage_relay)),
      participant_(mission.lockstep.domain_id, kWorldParticipantName, dds::world_participant_id(),
                   mission_participants(mission.robots.count), &roster_,
                   endpoint_plan_.empty() ? nullptr : &endpoint_plan_),
      noise_rng_(make_stream(mission.seed, kWorldStream ^ 0x4E4F495345ULL)) {
  for (int i = 0; i < mission_.robots.count; ++i) {
    auto* topic = participant_.topic<swarm_dds::SensingPubSubType>(dds::sensing_topic(i));
    sensing_writers_.push_back(participant_.writer(topic, "world_writer"));
  }
  tick_writer_ = participant_.writer(participant_.topic<swarm_dds::TickPubSubType>(dds::kTickTopic), "world_writer");
  for (const auto& f : mission_.failures) {
    if (f.kind == FailureSpec::Kind::kStop) dead_notices_.emplace_back(f.robot, f.step + f.stop_steps);
  }
  no_show_.assign(static_cast<std::size_t>(mission_.robots.count), false);
  ready_.assign(static_cast<std::size_t>(mission_.robots.count), false);
  command_reader_ = participant_.reader(participant_.topic<swarm_dds::CommandPubSubType>(dds::kCommandTopic),
                                        "agent_reader", &commands_inbox_);
  state_reader_ = participant_.reader(participant_.topic<swarm_dds::RobotStatePubSubType>(dds::kRobotStateTopic),
                                      dds::alive_reader_profile(mission.robots.count), &liveliness_watch_);
  if (mission_.clock.wall()) {
    participant_.reader(participant_.topic<swarm_dds::EStopPubSubType>(dds::kEStopTopic), "estop_reader", &estop_inbox_);
  }
  if (mission_.lockstep.coverage_relay) {
    delta_reader_ = participant_.reader(participant_.topic<swarm_dds::CoveragePubSubType>(dds::kCoverageTopic),
                                        "agent_reader", &deltas_inbox_);
    relay_writer_ = participant_.writer(
        participant_.topic<swarm_dds::CoverageBundlePubSubType>(dds::kCoverageRelayTopic), "world_writer");
  }
  participant_.enable();  // with static discovery: announced once, with all of the above
}

void WorldNode::wait_for_agents() {
  if (!agents_matched_within_timeout()) {
    throw std::runtime_error(fmt::format("discovery timed out after {:g} s: {}", options_.discovery_timeout_s,
                                         agents_report(sim_.live_robots(), ready_needed())));
  }
}

bool WorldNode::ready_needed() const { return !mission_.clock.wall() && options_.resume_path.empty(); }

std::string WorldNode::agents_report(const std::vector<RobotId>& live, bool ready_needed) const {
  int sensing = 0;
  int ready = 0;
  for (RobotId i : live) {
    sensing += dds::matched_readers(sensing_writers_[i]) > 0 ? 1 : 0;
    ready += ready_[i] ? 1 : 0;
  }
  std::string text = fmt::format("{} of {} command writers and {} sensing readers matched",
                                 dds::matched_writers(command_reader_), live.size(), sensing);
  if (ready_needed) text += fmt::format(", {} agents ready", ready);
  return text;
}

void WorldNode::take_ready_announcements() {
  for (const auto& writer : commands_inbox_.drain_gone()) command_binding_.release(writer);
  for (const auto& received : commands_inbox_.drain()) {
    const auto& sample = received.sample;
    const int id = sample.robot_id();
    std::string why;
    if (!sample.ready()) {
      why = fmt::format("a command of robot {} for step {} before step 0", id, sample.step());
    } else if (id >= mission_.robots.count) {
      why = fmt::format("a ready announcement of unknown robot {}", id);
    } else {
      why = command_binding_.claim(received.writer, id);
    }
    if (!why.empty()) {
      ++rejected_samples_;
      spdlog::warn("world: rejected a command sample: {}", why);
      continue;
    }
    ready_[id] = true;
  }
}

bool WorldNode::agents_matched_within_timeout() {
  const auto deadline = Clock::now() + std::chrono::duration<double>(options_.discovery_timeout_s);
  // Every live robot's agent (all of them at the start; a resumed world may have dead ones).
  const auto live = sim_.live_robots();
  const int n = static_cast<int>(live.size());
  // A resumed world's agents said so long ago (the history may have lost it); on the wall
  // clock agents do not wait for their peers.
  const bool need_ready = ready_needed();
  auto all_matched = [&] {
    if (need_ready) take_ready_announcements();
    if (dds::matched_writers(command_reader_) < n) return false;
    if (relay_writer_ != nullptr &&
        (dds::matched_writers(delta_reader_) < n || dds::matched_readers(relay_writer_) < n)) {
      return false;
    }
    for (RobotId i : live) {
      if (dds::matched_readers(sensing_writers_[i]) < 1 || (need_ready && !ready_[i])) return false;
    }
    return true;
  };
  std::vector<std::string> agents;
  for (RobotId i : live) agents.push_back(agent_participant_name(i));
  // A long discovery (hundreds of processes on a few cores) says what it still lacks.
  ProgressTicker progress(kDiscoveryProgressPeriod);
  while (!all_matched()) {
    if (stop_requested_) throw std::runtime_error("stopped while waiting for agents");
    const auto now = Clock::now();
    if (now > deadline) return false;
    if (const auto asked = participant_.mend_discovery(agents); !asked.empty()) {
      spdlog::info("world: discovery stalled: asked {} agents it lacks (first {}) to announce anew", asked.size(),
                   asked.front());
    }
    if (progress.due(now)) {
      spdlog::warn("world: still waiting for agents after {:.0f} s: {}; {} participants known, {} dropped by lease "
                   "so far",
                   progress.elapsed_s(now), agents_report(live, need_ready),
                   roster_.known(), roster_.dropped_by_lease());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  participant_.discovery_complete();
  spdlog::debug("world: all {} agents matched", n);
  return true;
}

void WorldNode::notify_declared_dead(std::optional<Step> now) {
  for (auto it = dead_notices_.begin(); it != dead_notices_.end();) {
    if (now && it->second > *now) {
      ++it;
      continue;
    }
    swarm_dds::Sensing s;
    s.robot_id(static_cast<std::uint16_t>(it->first));
    s.step(static_cast<std::uint32_t>(sim_.step()));
    s.phase(static_cast<uint8_t>(dds::Phase::kDeclaredDead));
    dds::write_or_throw(sensing_writers_[it->first], s, "the death notice of robot " + std::to_string(it->first));
    it = dead_notices_.erase(it);
  }
}

void WorldNode::publish_step(dds::Phase phase) {
  const auto live = sim_.live_robots();
  const auto back = sim_.returning_at(sim_.step() + 1);
  const std::vector<std::uint16_t> joining(back.begin(), back.end());
  for (RobotId i : live) {
    SensingFrame frame = mission_.clock.wall() ? noisy_sensing(i) : sim_.sense(i);
    if (i < applied_steps_.size()) frame.applied_command_step = applied_steps_[i];
    swarm_dds::Sensing s = dds::to_sample(frame, live);
    s.phase(static_cast<uint8_t>(phase));
    s.joining(joining);
    dds::write_or_throw(sensing_writers_[i], s, "a sensing sample");
  }
  swarm_dds::Tick tick;
  tick.step(sim_.step());
  tick.phase(static_cast<uint8_t>(phase));
  tick.coverage_pct(100.0 * sim_.coverage().covered_cells() / std::max(1, sim_.coverage().free_cells()));
  tick.live_robots(std::vector<uint16_t>(live.begin(), live.end()));
  dds::write_or_throw(tick_writer_, tick, "a tick");
}

std::optional<std::pair<Step, VelocityCommand>> WorldNode::checked_command(const dds::Received<swarm_dds::Command>& received) {
  auto checked = dds::from_sample(received.sample, limits_);
  if (!checked.value) {
    ++rejected_samples_;
    spdlog::warn("world: rejected a command sample: {}", checked.error);
    return std::nullopt;
  }
  const int id = received.sample.robot_id();
  if (const std::string why = command_binding_.claim(received.writer, id); !why.empty()) {
    ++rejected_samples_;
    spdlog::warn("world: rejected a command sample: {}", why);
    return std::nullopt;
  }
  return *checked.value;
}

void WorldNode::file_command(const dds::Received<swarm_dds::Command>& received, Step k,
                             const std::vector<bool>& expected, StepCommands& commands) {
  const auto& sample = received.sample;
  if (sample.ready()) return;  // from before step 0 (a resumed world gets the history)
  const auto checked = checked_command(received);
  if (!checked) return;
  const auto& [step, command] = *checked;
  const RobotId id = sample.robot_id();
  agent_rejected_[id] = std::max(agent_rejected_[id], static_cast<std::int64_t>(sample.rejected_samples()));
  if (step < k) return;  // late duplicate of an earlier step
  if (step > k && step <= k + kEarlyCommandSteps && expected[id]) {
    early_commands_[step].emplace(id, command);
    digests_[step].emplace(id, sample.replica_digest());
    return;
  }
  if (step > k || !expected[id]) {
    ++rejected_samples_;
    spdlog::warn("world: rejected a command of robot {} for step {} at step {}", id, step, k);
    return;
  }
  commands[id] = command;
  digests_[step][id] = sample.replica_digest();
}

void WorldNode::await_final_frames(const StepCommands& goodbyes) {
  // An agent that did not answer may have lost the final frame; were this process gone
  // before the 1 s heartbeat repaired it, the agent would wait world_timeout_s for a
  // world that is not coming back. So its sensing writer gets up to 3 s in all for the
  // frame to be acknowledged.
  const auto deadline = Clock::now() + std::chrono::seconds(3);
  for (RobotId i : sim_.live_robots()) {
    if (goodbyes[i].has_value()) continue;
    const double left_s = std::chrono::duration<double>(deadline - Clock::now()).count();
    if (left_s <= 0.0 ||
        sensing_writers_[i]->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(left_s)) !=
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      spdlog::warn("world: robot {} did not acknowledge the end of the run", i);
    }
  }
}

JournalStep WorldNode::collect_commands(Step k, const std::vector<RobotId>& live, Clock::duration timeout) {
  StepCommands commands(static_cast<std::size_t>(mission_.robots.count));
  std::vector<bool> expected(commands.size(), false);
  for (RobotId i : live) expected[i] = true;
  // Commands that came before their step (a resumed world gets the agents' history).
  if (auto early = early_commands_.find(k); early != early_commands_.end()) {
    for (const auto& [id, command] : early->second) {
      if (expected[id]) commands[id] = command;
    }
  }
  early_commands_.erase(early_commands_.begin(), early_commands_.upper_bound(k));
  // Robots still to hear from: not those whose lease has been expired for kLostGrace (a
  // lease that comes back within it was a late assertion, not a dead process).
  std::map<int, double> gone;
  auto waiting_for = [&] {
    gone = liveliness_watch_.lost_now();
    const double now = steady_now_s();
    return static_cast<std::size_t>(
        std::count_if(live.begin(), live.end(), [&](RobotId i) { return !commands[i] && still_waited_for(i, gone, now); }));
  };
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    const auto seen = waker_.generation();
    for (const auto& writer : commands_inbox_.drain_gone()) command_binding_.release(writer);
    for (const auto& received : commands_inbox_.drain()) file_command(received, k, expected, commands);
    const std::size_t missing = waiting_for();
    if (missing == 0 || stop_requested_) break;
    // Each missing robot sends at least one sample (a lease expiry wakes us too).
    if (!waker_.wait_after(seen, deadline, missing) && Clock::now() >= deadline) break;
  }
  JournalStep decided{std::move(commands), {}, std::nullopt, {}};
  for (RobotId i : live) {
    if (!decided.commands[i] && (gone.count(i) > 0 || no_show_[i])) decided.lost.push_back(i);
  }
  decided.replicas_agree = replicas_agree(k, live, decided.commands);
  digests_.erase(digests_.begin(), digests_.upper_bound(k));
  return decided;
}

bool WorldNode::still_waited_for(RobotId i, const std::map<int, double>& gone, double now_s) const {
  const auto it = gone.find(i);
  return !no_show_[i] && (it == gone.end() || now_s - it->second < kLostGrace);
}

void WorldNode::relay_deltas(Step k, const std::vector<RobotId>& live) {
  swarm_dds::CoverageBundle bundle;
  bundle.step(static_cast<std::uint32_t>(k));
  std::vector<bool> heard(static_cast<std::size_t>(mission_.robots.count), false);
  auto waiting_for = [&] {
    const auto gone = liveliness_watch_.lost_now();
    const double now = steady_now_s();
    return static_cast<std::size_t>(
        std::count_if(live.begin(), live.end(), [&](RobotId i) { return !heard[i] && still_waited_for(i, gone, now); }));
  };
  const auto deadline = Clock::now() + std::chrono::milliseconds(mission_.lockstep.command_timeout_ms);
  for (;;) {
    const auto seen = waker_.generation();
    for (const auto& writer : deltas_inbox_.drain_gone()) delta_binding_.release(writer);
    for (auto& received : deltas_inbox_.drain()) {
      // The agents check each delta as they check a peer's (dds::from_sample); the world
      // vouches only for who sent it.
      const int id = received.sample.robot_id();
      std::string why = id < mission_.robots.count ? delta_binding_.claim(received.writer, id)
                                                   : fmt::format("a delta of unknown robot {}", id);
      if (!why.empty()) {
        ++rejected_samples_;
        spdlog::warn("world: rejected a coverage delta: {}", why);
        continue;
      }
      if (received.sample.step() == k) heard[id] = true;
      bundle.deltas().push_back(std::move(received.sample));
    }
    const std::size_t missing = waiting_for();
    if (missing == 0 || stop_requested_) break;
    if (!waker_.wait_after(seen, deadline, missing) && Clock::now() >= deadline) {
      spdlog::warn("world: step {}: relayed the deltas without those of {} robots", k, missing);
      break;
    }
  }
  dds::write_or_throw(relay_writer_, bundle, fmt::format("the coverage bundle of step {}", k));
}

std::optional<bool> WorldNode::replicas_agree(Step k, const std::vector<RobotId>& live, const StepCommands& commands) {
  if (k % static_cast<Step>(mission_.exchange_period()) != 0) return std::nullopt;
  const auto of_step = digests_.find(k);
  if (of_step == digests_.end()) return std::nullopt;
  std::map<std::uint64_t, std::vector<RobotId>> holders;
  for (RobotId i : live) {
    if (const auto d = of_step->second.find(i); commands[i] && d != of_step->second.end()) holders[d->second].push_back(i);
  }
  std::size_t checked = 0;
  for (const auto& [digest, robots] : holders) checked += robots.size();
  if (checked < 2) return std::nullopt;
  const bool agree = holders.size() == 1;
  if (agree != replicas_agreed_last_) {
    std::string groups;
    for (const auto& [digest, robots] : holders) {
      groups += " {";
      for (RobotId r : robots) groups += (groups.back() == '{' ? "" : " ") + std::to_string(r);
      groups += "}";
    }
    if (agree) {
      spdlog::info("world: replicas agree again at step {}", k);
    } else {
      spdlog::warn("world: replicas differ at step {}: robots by digest{}", k, groups);
    }
    replicas_agreed_last_ = agree;
  }
  return agree;
}

void WorldNode::resume() {
  const CommandJournal read = read_command_journal(options_.resume_path);
  if (!read.warning.empty()) spdlog::warn("world: {}", read.warning);
  if (read.mission != options_.mission_args || read.robots != mission_.robots.count) {
    throw CheckpointError("checkpoint " + options_.resume_path + " is of another mission: it was written by a world run with '" +
                          read.mission + "' (" + std::to_string(read.robots) + " robots), this one runs with '" +
                          options_.mission_args + "' (" + std::to_string(mission_.robots.count) + " robots)");
  }
  start_recording();  // only once the checkpoint is known good: the old recording stays otherwise
  for (const auto& decided : read.steps) {
    if (sim_.done()) break;
    apply(decided);
  }
  journal_ = std::make_unique<CommandJournalWriter>(options_.resume_path, read);
  spdlog::info("world: resumed from {} at step {}", options_.resume_path, sim_.step());
  // Each agent trusts the first writer of its sensing topic and lets it go once that
  // writer is unmatched: the killed world's participant lease (3 s, deploy/qos) must run
  // out before this world speaks.
  const auto lease_end = Clock::now() + kParticipantLease;
  while (Clock::now() < lease_end && !stop_requested_) std::this_thread::sleep_for(std::chrono::milliseconds(20));
}

void WorldNode::start_recording() {
  if (options_.record_path.empty()) return;
  recorder_ = std::make_unique<RunRecorder>(options_.record_path, sim_, options_.record_every, options_.mission_args);
}

void WorldNode::admit_returning(Step k, JournalStep& decided) {
  if (lost_since_.empty()) return;
  const auto gone = liveliness_watch_.lost_now();
  for (auto it = lost_since_.begin(); it != lost_since_.end();) {
    const auto [id, since] = *it;
    const auto asked = liveliness_watch_.announced_step(static_cast<int>(id));
    if (!asked || *asked < since || gone.count(static_cast<int>(id)) > 0) {
      ++it;
      continue;
    }
    // Back after the next exchange, whose snapshot its peers write it.
    const auto period = static_cast<Step>(mission_.exchange_period());
    const Step snapshot_step = (k / period + 1) * period;
    decided.returns.emplace_back(id, snapshot_step + 1);
    no_show_[id] = false;
    swarm_dds::Sensing s;
    s.robot_id(id);
    s.step(snapshot_step);
    s.phase(static_cast<uint8_t>(dds::Phase::kAdmitted));
    dds::write_or_throw(sensing_writers_[id], s, "the admission of robot " + std::to_string(id));
    spdlog::info("world: robot {}, lost since step {}, asked to come back: back from step {}", id, since,
                 snapshot_step + 1);
    it = lost_since_.erase(it);
  }
}

void WorldNode::apply(const JournalStep& decided) {
  for (const auto& [id, back] : decided.returns) {
    sim_.schedule_return(id, back);
    lost_since_.erase(id);
  }
  if (decided.replicas_agree) sim_.record_replica_check(*decided.replicas_agree);
  for (RobotId i : decided.lost) {
    sim_.declare_lost(i);
    lost_since_[i] = sim_.step() + 1;
    // Should its process only be stopped, it reads this once it goes on, and ends.
    dead_notices_.emplace_back(i, sim_.step() + 1);
  }
  sim_.advance(decided.commands);
  if (recorder_) recorder_->record(sim_, decided.commands);
}

void WorldNode::wait_for_rejoining(Step k) {
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.discovery_timeout_s));
  for (RobotId id : sim_.returning_at(k + 1)) {
    auto ready = [&, robot = id] {
      const auto announced = liveliness_watch_.announced_step(robot);
      return announced && *announced >= k + 1 && dds::matched_readers(sensing_writers_[robot]) > 0;
    };
    while (!ready() && !stop_requested_ && Clock::now() < deadline) {
      const auto seen = waker_.generation();
      waker_.wait_after(seen, deadline);
    }
    if (ready()) {
      spdlog::info("world: robot {}'s restarted agent is ready: back from step {}", id, k + 1);
    } else {
      no_show_[id] = true;
      spdlog::error("world: robot {}'s restarted agent did not announce itself in {} s: back from step {}, it is lost "
                    "then", id, options_.discovery_timeout_s, k + 1);
    }
  }
}

void WorldNode::journal(Step k, const JournalStep& decided) {
  if (!journal_) return;
  journal_->append(k, decided);
  if ((k + 1) % options_.checkpoint_every == 0) journal_->flush();
}

RunSummary WorldNode::run() { return mission_.clock.wall() ? run_wall() : run_lockstep(); }

RunSummary WorldNode::run_lockstep() {
  const auto t0 = Clock::now();
  if (!options_.resume_path.empty()) {
    resume();
  } else {
    start_recording();
    if (!options_.checkpoint_path.empty()) {
      journal_ = std::make_unique<CommandJournalWriter>(options_.checkpoint_path, options_.mission_args,
                                                        mission_.robots.count);
    }
  }
  wait_for_agents();
  notify_declared_dead(sim_.step());  // a resumed world: notices that fell due before
  const auto taken_now = [&] { return commands_inbox_.taken() + liveliness_watch_.taken() + deltas_inbox_.taken(); };
  const auto usage_at_start = dds::ProcessUsage::now();
  const std::uint64_t taken_at_start = taken_now();
  const auto t_start = Clock::now();
  discovery_s_ = std::chrono::duration<double>(t_start - t0).count();
  auto next_step_at = Clock::now();
  while (!sim_.done() && !stop_requested_) {
    const Step k = sim_.step();
    if (options_.step_period.count() > 0) {
      std::this_thread::sleep_until(next_step_at);
      next_step_at = std::max(next_step_at + options_.step_period, Clock::now());
    }
    publish_step(dds::Phase::kRunning);
    const auto live = sim_.live_robots();
    if (relay_writer_ != nullptr && k % static_cast<Step>(mission_.exchange_period()) == 0) relay_deltas(k, live);
    auto decided = collect_commands(k, live, std::chrono::milliseconds(mission_.lockstep.command_timeout_ms));
    for (RobotId i : live) {
      if (decided.commands[i]) continue;
      if (std::find(decided.lost.begin(), decided.lost.end(), i) != decided.lost.end()) {
        spdlog::warn("world: robot {} is gone (its lease expired, no command for step {}): dead from step {}", i, k,
                     k + 1);
      } else {
        spdlog::warn("world: robot {} sent no command for step {} in time; it holds still", i, k);
      }
    }
    admit_returning(k, decided);
    wait_for_rejoining(k);
    journal(k, decided);
    apply(decided);
    notify_declared_dead(sim_.step());
    if (options_.progress) {
      options_.progress(sim_.step(), 100.0 * sim_.coverage().covered_cells() / std::max(1, sim_.coverage().free_cells()),
                        static_cast<int>(sim_.live_robots().size()));
    }
  }
  const auto t_end = Clock::now();
  steps_usage_ = dds::steps_usage(usage_at_start, dds::ProcessUsage::now());
  steps_usage_["steps_samples_taken"] = static_cast<double>(taken_now() - taken_at_start);
  if (journal_) journal_->flush();
  publish_step(stop_requested_ ? dds::Phase::kAborted : dds::Phase::kFinished);
  notify_declared_dead(std::nullopt);
  // Let the agents read the end of the run before this process goes away: each answers
  // the final frame with one more command for its step, then exits. One budget of 2 s
  // for all; within it, a lost final frame is still repaired by the 1 s heartbeat.
  const auto goodbyes = collect_commands(sim_.step(), sim_.live_robots(), std::chrono::seconds(2)).commands;
  spdlog::debug("world: {} of {} agents acknowledged the end of the run",
                std::count_if(goodbyes.begin(), goodbyes.end(), [](const auto& c) { return c.has_value(); }),
                sim_.live_robots().size());
  await_final_frames(goodbyes);

  RunSummary s = sim_.summary();
  // The leases of agents that died late in the run may still be running: wait for them
  // (at most 3 s, a lease being 1 s), so every failure gets its detection time.
  const auto lease_deadline = Clock::now() + std::chrono::seconds(3);
  auto all_seen = [&] {
    s.liveliness_lost_at_s = liveliness_watch_.lost_at_s();
    return std::all_of(s.failures.begin(), s.failures.end(),
                       [&](const RobotFailure& f) { return s.liveliness_lost_at_s.count(f.robot) > 0; });
  };
  while (!all_seen() && Clock::now() < lease_deadline) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  s.driver = "lockstep-dds";
  s.rejected_samples += rejected_samples_;
  for (const auto& [robot, n] : agent_rejected_) s.rejected_samples += n;
  s.rejected_samples += static_cast<std::int64_t>(dds::undecodable_payloads().load());
  s.wall_s = std::chrono::duration<double>(t_end - t_start).count();
  s.steps_per_s = s.wall_s > 0.0 ? static_cast<double>(s.steps) / s.wall_s : 0.0;
  spdlog::info("world: every agent was matched in {:.2f} s", discovery_s_);
  if (recorder_) {
    recorder_->write_current(sim_);
    recorder_->finish(s);
  }
  return s;
}

}  // namespace swarm
