#include "deploy/bridge/robot_bridge.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <stdexcept>

#include "common/discovery_timing.hpp"

namespace swarm::bridge {

RobotBridge::RobotBridge(const MissionConfig& mission, RobotId robot, double watchdog_s)
    : mission_(mission),
      robot_(robot),
      watchdog_(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(watchdog_s)),
                mission.clock.hold_periods(mission.link)),
      limits_(dds::limits_of(mission, 0)),
      commands_(waker_),
      estops_(waker_),
      truths_(waker_),
      ticks_(waker_),
      participant_(mission.lockstep.domain_id, bridge_participant_name(robot),
                   dds::bridge_participant_id(robot, mission.robots.count),
                   mission_participants(mission.robots.count, true)) {
  if (robot >= mission.robots.count) {
    throw std::invalid_argument("bridge: robot id " + std::to_string(robot) +
                                " out of range (robots: " + std::to_string(mission.robots.count) + ")");
  }
  using namespace swarm_dds;
  sensing_writer_ =
      participant_.writer(participant_.topic<SensingPubSubType>(dds::sensing_topic(robot)), "world_writer");
  participant_.reader(participant_.topic<CommandPubSubType>(dds::kCommandTopic), "agent_reader", &commands_);
  participant_.reader(participant_.topic<EStopPubSubType>(dds::kEStopTopic), "estop_reader", &estops_);
  auto* truth_topic = participant_.topic<RobotTruthPubSubType>(dds::kTruthTopic);
  truth_writer_ = participant_.writer(truth_topic, "truth_writer");
  participant_.reader(truth_topic, "truth_reader", &truths_);
  participant_.reader(participant_.topic<TickPubSubType>(dds::kTickTopic), "world_reader", &ticks_);
}

void RobotBridge::drain() {
  for (const auto& writer : commands_.drain_gone()) command_binding_.release(writer);
  for (const auto& received : commands_.drain()) {
    if (received.sample.robot_id() != robot_) continue;  // another robot's
    auto checked = dds::from_sample(received.sample, limits_);
    if (!checked.value) {
      ++stats_.rejected_samples;
      spdlog::warn("bridge {}: rejected a command: {}", robot_, checked.error);
      continue;
    }
    if (const std::string why = command_binding_.claim(received.writer, robot_); !why.empty()) {
      ++stats_.rejected_samples;
      spdlog::warn("bridge {}: rejected a command: {}", robot_, why);
      continue;
    }
    const auto& [step, command] = *checked.value;
    // A command for a period this bridge has not sensed yet is forged or of another run.
    if (static_cast<std::int64_t>(step) > stats_.sensing_written) {
      ++stats_.rejected_samples;
      spdlog::warn("bridge {}: rejected a command for period {}, the robot is at period {}", robot_, step,
                   stats_.sensing_written);
      continue;
    }
    if (!watchdog_.take(command.velocity, step, Clock::now())) continue;  // late, and overtaken
    ++stats_.commands_taken;
  }
  for (const auto& received : estops_.drain()) {
    const bool stop = received.sample.stop();
    if (stop != estop_) {
      spdlog::warn("bridge {}: e-stop {}{}{}", robot_, stop ? "on" : "off",
                   received.sample.reason().empty() ? "" : ": ", received.sample.reason());
    }
    estop_ = stop;
  }
  for (const auto& received : truths_.drain()) {
    const auto& t = received.sample;
    if (t.robot_id() == robot_ || t.robot_id() >= mission_.robots.count) continue;
    if (!std::isfinite(t.x()) || !std::isfinite(t.y()) || !std::isfinite(t.theta())) {
      ++stats_.rejected_samples;
      continue;
    }
    auto& peer = peers_[t.robot_id()];
    if (!peer.track.take(Pose2{Vec2(t.x(), t.y()), t.theta()}, received.source_time_s)) continue;  // not newer
    peer.came = Clock::now();
  }
  for (const auto& received : ticks_.drain()) {
    if (received.sample.phase() <= static_cast<std::uint8_t>(dds::Phase::kAborted)) {
      phase_ = static_cast<dds::Phase>(received.sample.phase());
    }
  }
}

void RobotBridge::publish_sensing(const SensingFrame& frame, const std::vector<RobotId>& live, dds::Phase phase) {
  SensingFrame reported = frame;
  reported.applied_command_step = applied_step_;
  swarm_dds::Sensing s = dds::to_sample(reported, live);
  s.phase(static_cast<std::uint8_t>(phase));
  if (!sensing_writer_->write(&s)) spdlog::error("bridge {}: sensing write failed", robot_);
  ++stats_.sensing_written;
}

Vec2 RobotBridge::command_now() {
  drain();
  applied_step_ = 0;
  if (estop_) {
    ++stats_.estop_periods;
    return Vec2(0.0, 0.0);
  }
  const CommandWatchdog::Decision d = watchdog_.apply(Clock::now());
  if (d.hold != CommandWatchdog::Hold::kNone) {
    ++stats_.watchdog_periods;
    if (d.hold == CommandWatchdog::Hold::kPeriodsUsed) ++stats_.overheld_periods;
    if (d.hold != holding_ && d.hold == CommandWatchdog::Hold::kStale) {
      spdlog::warn("bridge {}: watchdog: no command for {:.3f} s, the robot holds still", robot_, d.age_s);
    } else if (d.hold != holding_ && d.hold == CommandWatchdog::Hold::kPeriodsUsed) {
      spdlog::debug(
          "bridge {}: watchdog: the command of {:.3f} s ago was applied for its {} periods, the robot holds "
          "still",
          robot_, d.age_s, watchdog_.max_periods());
    }
    holding_ = d.hold;
    return Vec2(0.0, 0.0);
  }
  if (holding_ == CommandWatchdog::Hold::kStale) spdlog::info("bridge {}: commands again, the robot moves", robot_);
  holding_ = CommandWatchdog::Hold::kNone;
  applied_step_ = d.step;
  return d.velocity;
}

bool RobotBridge::estopped() {
  drain();
  return estop_;
}

void RobotBridge::publish_truth(Step step, const Pose2& pose, double ahead_s) {
  swarm_dds::RobotTruth t;
  t.robot_id(robot_);
  t.step(static_cast<std::uint32_t>(step));
  t.x(pose.position.x());
  t.y(pose.position.y());
  t.theta(pose.heading);
  const auto holds_at = std::chrono::system_clock::now().time_since_epoch() +
                        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(ahead_s));
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(holds_at).count();
  const eprosima::fastrtps::Time_t stamp(static_cast<std::int32_t>(ns / 1000000000),
                                         static_cast<std::uint32_t>(ns % 1000000000));
  if (truth_writer_->write_w_timestamp(&t, eprosima::fastrtps::rtps::c_InstanceHandle_Unknown, stamp) !=
      eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    spdlog::error("bridge {}: truth write failed", robot_);
  }
}

const std::map<RobotId, RobotBridge::PeerTruth>& RobotBridge::peer_truths() {
  drain();
  return peers_;
}

int RobotBridge::truth_readers() const { return dds::matched_readers(truth_writer_); }

dds::Phase RobotBridge::run_phase() {
  drain();
  return phase_;
}

}  // namespace swarm::bridge
