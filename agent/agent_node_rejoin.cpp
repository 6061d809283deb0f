// A robot's way back into a lockstep mission: the lowest live agent hands a returning
// robot its snapshot of the replica; the new process of a robot declared dead asks the
// world to take it back, restores the snapshot, and says it is ready. The lockstep loop
// itself is AgentNode::run_lockstep (agent/agent_node.cpp).
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <thread>

#include "agent/agent_node.hpp"
#include "idl/proto/snapshot_codec.hpp"

namespace swarm {

void AgentNode::hand_over_snapshots(Step k, const std::vector<RobotId>& live, const std::vector<RobotId>& joining) {
  if (live.empty() || *std::min_element(live.begin(), live.end()) != self_) return;
  for (RobotId joiner : joining) {  // ids checked by from_sample
    if (std::find(live.begin(), live.end(), joiner) != live.end()) continue;
    if (snapshot_writer_ == nullptr) {
      snapshot_writer_ = participant_.writer(participant_.topic<swarm_dds::SnapshotPubSubType>(dds::kSnapshotTopic),
                                             "agent_writer");
    }
    const std::vector<std::uint8_t> bytes = encode_snapshot(core_.snapshot(joiner));
    swarm_dds::Snapshot sample;
    sample.joiner(joiner);
    sample.sender(self_);
    sample.step(k);
    sample.replica(bytes);
    if (!snapshot_writer_->write(&sample)) spdlog::error("agent {}: snapshot write failed", self_);
    spdlog::info("agent {}: wrote robot {} its snapshot of step {} ({} bytes)", self_, joiner, k, bytes.size());
  }
}

bool AgentNode::restore_from_inbox(Step after) {
  for (const auto& writer : snapshot_inbox_.drain_gone()) snapshot_binding_.release(writer);
  for (const auto& received : snapshot_inbox_.drain()) {
    const swarm_dds::Snapshot& sample = received.sample;
    if (sample.joiner() != self_ || sample.step() < after) continue;  // another robot's, or of an earlier restart
    if (const std::string why = snapshot_binding_.claim(received.writer, sample.sender()); !why.empty()) {
      reject("snapshot", why);
      continue;
    }
    const DecodedSnapshot decoded = decode_snapshot(sample.replica(), mission_.robots.count);
    if (!decoded.value) {
      reject("snapshot", decoded.error);
      continue;
    }
    const ReplicaSnapshot& snapshot = *decoded.value;
    if (snapshot.step != after || sample.step() != after || snapshot.sender != sample.sender()) {
      reject("snapshot", "robot " + std::to_string(sample.sender()) + " sent one of step " + std::to_string(snapshot.step) +
                             " (sample: step " + std::to_string(sample.step()) + ", sender " +
                             std::to_string(snapshot.sender) + "), robot " + std::to_string(self_) +
                             " needs step " + std::to_string(after));
      continue;
    }
    try {
      core_.restore(snapshot);
    } catch (const std::invalid_argument& e) {
      reject("snapshot", e.what());
      continue;
    }
    spdlog::info("agent {}: restored the replica of robot {} after step {} ({} bytes, coverage digest {:016x})", self_,
                 snapshot.sender, after, sample.replica().size(), core_.coverage().digest());
    return true;
  }
  return false;
}

std::optional<Step> AgentNode::ask_to_return() {
  // The robot's own topic keeps the world's last frames: a new process finds the notice
  // of its death there.
  std::optional<Step> declared_at;
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.world_timeout_s));
  auto last_ask = Clock::now() - std::chrono::seconds(10);
  while (!stop_requested_ && Clock::now() < deadline) {
    const auto seen = waker_.generation();
    drain_sensing();
    for (const auto& s : pending_sensing_) {
      if (s.phase() == static_cast<uint8_t>(dds::Phase::kDeclaredDead)) declared_at = std::max(declared_at.value_or(0), s.step());
      if (s.phase() == static_cast<uint8_t>(dds::Phase::kAdmitted) && declared_at && s.step() > *declared_at) {
        pending_sensing_.clear();
        return s.step() + 1;
      }
    }
    // Asked again every second: the world may not take this writer's samples yet (a
    // restarted process's, while the old one's are still matched).
    if (declared_at && Clock::now() - last_ask > std::chrono::seconds(1)) {
      swarm_dds::RobotState ask = dds::to_sample(PeerState{self_, *declared_at, Pose2{}, AgentMode::kFailed});
      if (!state_writer_->write(&ask)) spdlog::error("agent {}: robot_state write failed", self_);
      last_ask = Clock::now();
    }
    waker_.wait_after(seen, std::min(deadline, Clock::now() + std::chrono::seconds(1)));
  }
  return std::nullopt;
}

Step AgentNode::rejoin(Step back) {
  const Step after = back - 1;
  if (snapshot_reader_ == nullptr) {
    snapshot_reader_ = participant_.reader(participant_.topic<swarm_dds::SnapshotPubSubType>(dds::kSnapshotTopic),
                                           "agent_reader", &snapshot_inbox_);
  }
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.world_timeout_s));
  while (!stop_requested_) {
    const auto seen = waker_.generation();
    if (restore_from_inbox(after)) break;
    if (!waker_.wait_after(seen, deadline) && Clock::now() >= deadline) {
      throw std::runtime_error("no snapshot of step " + std::to_string(after) + " for robot " + std::to_string(self_) +
                               " came from a peer in " + std::to_string(options_.world_timeout_s) + " s");
    }
  }
  while (!stop_requested_ && dds::matched_writers(sensing_reader_) < 1) {
    if (Clock::now() > deadline) throw std::runtime_error("the world's sensing writer did not match");
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  stats_.last_step = after;
  // The world waits for this before it takes the robot back at step `back`.
  swarm_dds::RobotState ready = dds::to_sample(PeerState{self_, back, Pose2{}, AgentMode::kSearching});
  if (!state_writer_->write(&ready)) spdlog::error("agent {}: robot_state write failed", self_);
  spdlog::info("agent {}: ready to be back at step {}", self_, back);
  return after;
}

}  // namespace swarm
