// The world's wall-clock loop (clock { mode: WALL }): the simulator back-end of a robot
// stack. It runs at its own rate and never waits for an agent; the lockstep loop is
// WorldNode::run_lockstep.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <thread>

#include "common/angles.hpp"
#include "world/world_node.hpp"
#include "common/clock_seconds.hpp"

namespace swarm {
namespace {

using Clock = std::chrono::steady_clock;



}  // namespace

SensingFrame WorldNode::noisy_sensing(RobotId i) {
  SensingFrame f = sim_.sense(i);
  const NoiseSpec& noise = mission_.noise;
  if (!noise.any()) return f;
  auto gauss = [this](double sigma) { return sigma > 0.0 ? std::normal_distribution<double>(0.0, sigma)(noise_rng_) : 0.0; };
  f.odometry.position += Vec2(gauss(noise.odometry_sigma), gauss(noise.odometry_sigma));
  f.odometry.heading = wrap_angle(f.odometry.heading + gauss(noise.heading_sigma));
  for (auto* readings : {&f.neighbours, &f.targets, &f.target_bodies}) {
    for (RangeBearing& r : *readings) {
      r.range = std::max(0.0, r.range + gauss(noise.range_sigma));
      r.bearing = wrap_angle(r.bearing + gauss(noise.bearing_sigma));
    }
  }
  return f;
}

void WorldNode::take_newest_commands(double now_s) {
  for (const auto& writer : commands_inbox_.drain_gone()) command_binding_.release(writer);
  // The link delays a command from when it came, not from this tick.
  for (auto& received : commands_inbox_.drain()) {
    const double arrived_s = received.arrived_s;
    command_link_->receive(std::move(received), arrived_s);
  }
  for (const auto& received : command_link_->deliver(now_s)) {
    const auto& sample = received.sample;
    const auto checked = checked_command(received);
    if (!checked) continue;
    const RobotId id = sample.robot_id();
    const auto& [step, command] = *checked;
    if (step > sim_.step()) {
      // A command for a step not yet sensed: forged, or of another run.
      ++rejected_samples_;
      spdlog::warn("world: rejected a command of robot {} for step {} at step {}", id, step, sim_.step());
      continue;
    }
    agent_rejected_[id] = std::max(agent_rejected_[id], static_cast<std::int64_t>(sample.rejected_samples()));
    auto& newest = newest_commands_[id];
    if (!newest || step >= newest->first) newest = std::make_pair(step, command);
  }
}

RunSummary WorldNode::run_wall() {
  if (!options_.resume_path.empty() || !options_.checkpoint_path.empty()) {
    throw std::invalid_argument("--checkpoint and --resume are for lockstep runs: a wall-clock run is not replayable");
  }
  start_recording();
  newest_commands_.assign(static_cast<std::size_t>(mission_.robots.count), std::nullopt);
  applied_steps_.assign(static_cast<std::size_t>(mission_.robots.count), 0);
  command_link_.emplace(mission_.link, mission_.seed, kWorldStream);
  // Robots whose agent is not up yet hold still; the run does not wait for them forever.
  if (!agents_matched_within_timeout()) {
    spdlog::warn("world: not every agent matched within {} s; the others' robots hold still",
                 options_.discovery_timeout_s);
  }
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(mission_.clock.period_s()));
  // A command holds until it is stale, and no longer than the agent kept its robot clear
  // of the others for (ClockSpec::hold_periods).
  const Step stale = std::min(mission_.clock.stale_steps(), mission_.clock.hold_periods(mission_.link));
  std::int64_t late_ticks = 0;
  const auto t_start = Clock::now();
  publish_step(dds::Phase::kRunning);
  auto next = t_start + period;
  while (!sim_.done() && !stop_requested_) {
    std::this_thread::sleep_until(next);
    const auto now = Clock::now();
    next += period;
    if (next <= now) {
      ++late_ticks;  // this machine fell behind: the world slows down, it does not skip
      next = now + period;
    }
    take_newest_commands(seconds_of(now));
    for (const auto& received : estop_inbox_.drain()) {
      if (received.sample.stop() != estop_) {
        spdlog::warn("world: e-stop {} at step {}{}{}", received.sample.stop() ? "on" : "off", sim_.step(),
                     received.sample.reason().empty() ? "" : ": ", received.sample.reason());
      }
      estop_ = received.sample.stop();
    }
    const Step k = sim_.step();
    StepCommands commands(static_cast<std::size_t>(mission_.robots.count));
    std::fill(applied_steps_.begin(), applied_steps_.end(), 0);
    for (RobotId i : sim_.live_robots()) {
      if (estop_) break;  // every robot holds still
      const auto& newest = newest_commands_[i];
      if (newest && newest->first + stale >= k) {
        commands[i] = newest->second;
        applied_steps_[i] = newest->first;
      }  // else: the watchdog holds it still
    }
    sim_.advance(commands);
    if (recorder_) recorder_->record(sim_, commands);
    publish_step(dds::Phase::kRunning);
    if (options_.progress) {
      options_.progress(sim_.step(), 100.0 * sim_.coverage().covered_cells() / std::max(1, sim_.coverage().free_cells()),
                        static_cast<int>(sim_.live_robots().size()));
    }
  }
  const auto t_end = Clock::now();
  publish_step(stop_requested_ ? dds::Phase::kAborted : dds::Phase::kFinished);
  // Let the agents read the end of the run (each answers with a command of the final step).
  const auto goodbye_deadline = Clock::now() + std::chrono::seconds(2);
  auto all_said_goodbye = [&] {
    for (RobotId i : sim_.live_robots()) {
      if (!newest_commands_[i] || newest_commands_[i]->first < sim_.step()) return false;
    }
    return true;
  };
  while (!all_said_goodbye() && Clock::now() < goodbye_deadline) {
    const auto seen = waker_.generation();
    take_newest_commands(seconds_of(Clock::now()));
    waker_.wait_after(seen, goodbye_deadline);
  }
  RunSummary s = sim_.summary();
  s.liveliness_lost_at_s = liveliness_watch_.lost_at_s();
  s.driver = "wall-dds";
  s.rejected_samples += rejected_samples_;
  for (const auto& [robot, n] : agent_rejected_) s.rejected_samples += n;
  s.rejected_samples += static_cast<std::int64_t>(dds::undecodable_payloads().load());
  s.wall_s = std::chrono::duration<double>(t_end - t_start).count();
  s.steps_per_s = s.wall_s > 0.0 ? static_cast<double>(s.steps) / s.wall_s : 0.0;
  if (late_ticks > 0) spdlog::info("world: {} of {} ticks began late", late_ticks, s.steps);
  if (recorder_) {
    recorder_->write_current(sim_);
    recorder_->finish(s);
  }
  return s;
}

}  // namespace swarm
