#include "idl/dds/writer_binding.hpp"

#include <mutex>
#include <utility>

#include "idl/dds/security.hpp"

namespace swarm::dds {

namespace {

using eprosima::fastrtps::rtps::InstanceHandle_t;

/// What writer_partition answers from (the process's participants and the writers they
/// discovered).
struct WriterPartitions {
  std::mutex mutex;
  std::map<InstanceHandle_t, std::string> remote;
  std::vector<std::pair<eprosima::fastrtps::rtps::GuidPrefix_t, std::string>> local;
};

WriterPartitions& writer_partitions() {
  static WriterPartitions partitions;
  return partitions;
}

/// The one partition of `partitions`, or empty (none or several: nobody's).
std::string single_partition(const std::vector<std::string>& partitions) {
  return partitions.size() == 1 ? partitions.front() : std::string();
}

}  // namespace

std::string writer_partition(const InstanceHandle_t& writer) {
  auto& p = writer_partitions();
  std::lock_guard<std::mutex> lock(p.mutex);
  for (const auto& [prefix, enclave] : p.local) {
    bool same = true;
    for (std::size_t i = 0; i < prefix.size && same; ++i) same = prefix.value[i] == writer.value[i];
    if (same) return enclave;
  }
  const auto it = p.remote.find(writer);
  return it == p.remote.end() ? std::string() : it->second;
}

void note_remote_writer(const eprosima::fastrtps::rtps::GUID_t& writer, const std::vector<std::string>& partitions,
                        eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERY_STATUS status) {
  using Status = eprosima::fastrtps::rtps::WriterDiscoveryInfo;
  InstanceHandle_t handle;
  handle = writer;
  auto& p = writer_partitions();
  std::lock_guard<std::mutex> lock(p.mutex);
  switch (status) {
    case Status::DISCOVERED_WRITER:
      p.remote[handle] = single_partition(partitions);
      break;
    case Status::CHANGED_QOS_WRITER:
      // The first partition holds: a writer that moves to another one speaks for nobody
      // (its samples were checked against the first when they matched).
      if (auto it = p.remote.find(handle); it != p.remote.end() && it->second != single_partition(partitions)) {
        it->second.clear();
      }
      break;
    default:
      p.remote.erase(handle);
      break;
  }
}

void note_local_participant(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix, const std::string& enclave) {
  auto& p = writer_partitions();
  std::lock_guard<std::mutex> lock(p.mutex);
  p.local.emplace_back(prefix, enclave);
}

int participant_id_of(const eprosima::fastrtps::rtps::InstanceHandle_t& writer) {
  return static_cast<int>(
      static_cast<std::uint32_t>(writer.value[8]) | (static_cast<std::uint32_t>(writer.value[9]) << 8) |
      (static_cast<std::uint32_t>(writer.value[10]) << 16) | (static_cast<std::uint32_t>(writer.value[11]) << 24));
}

bool written_by_fast_dds(const eprosima::fastrtps::rtps::InstanceHandle_t& writer) {
  return writer.value[0] == 0x01 && writer.value[1] == 0x0F;
}

namespace {

/// Under DDS-Security: why `writer`'s partition (the authenticated participant it names)
/// may not speak for `robot` as `speaker`, or empty if it may.
std::string secure_speaker_problem(const eprosima::fastrtps::rtps::InstanceHandle_t& writer, int robot,
                                   WriterBinding::Speaker speaker) {
  using Speaker = WriterBinding::Speaker;
  const std::string partition = writer_partition(writer);
  const std::string agent = agent_participant_name(robot), bridge = bridge_participant_name(robot);
  // The wall-clock referee clocks the mission in the world's stead.
  const bool world = partition == kWorldParticipantName || partition == kObserverParticipantName;
  bool allowed = false;
  std::string who;
  switch (speaker) {
    case Speaker::kAgent:
      allowed = partition == agent;
      who = agent;
      break;
    case Speaker::kWorld:
      allowed = world;
      who = kWorldParticipantName;
      break;
    case Speaker::kBridge:
      allowed = partition == bridge;
      who = bridge;
      break;
    case Speaker::kWorldOrBridge:
      allowed = world || partition == bridge;
      who = std::string(kWorldParticipantName) + " or " + bridge;
      break;
  }
  if (allowed) return {};
  return "a writer " + (partition.empty() ? std::string("of no known partition") : "of partition '" + partition + "'") +
         " speaks for robot " + std::to_string(robot) + ", for whom only " + who + " may";
}

}  // namespace

std::string WriterBinding::claim(const eprosima::fastrtps::rtps::InstanceHandle_t& writer, int robot) {
  if (security_enabled()) {
    if (std::string why = secure_speaker_problem(writer, robot, speaker_); !why.empty()) return why;
    return bind(writer, robot);
  }
  const int world = world_participant_id(), agent = agent_participant_id(robot);
  // A bridge of another vendor has no participant id to check: trust on first use.
  const int bridge = written_by_fast_dds(writer) ? bridge_participant_id(robot, robots_) : -1;
  const int id = participant_id_of(writer);
  bool allowed = true;
  std::string who;
  switch (speaker_) {
    case Speaker::kAgent:
      allowed = id == agent;
      who = "agent is participant " + std::to_string(agent);
      break;
    case Speaker::kWorld:
      allowed = id == world;
      who = "world is participant " + std::to_string(world);
      break;
    case Speaker::kBridge:
      allowed = bridge < 0 || id == bridge;
      who = "bridge is participant " + std::to_string(bridge);
      break;
    case Speaker::kWorldOrBridge:
      allowed = id == world || bridge < 0 || id == bridge;
      who = "world is participant " + std::to_string(world) + " and bridge " + std::to_string(bridge);
      break;
  }
  if (!allowed) {
    return "a writer of participant " + std::to_string(id) + " speaks for robot " + std::to_string(robot) + ", whose " +
           who;
  }
  return bind(writer, robot);
}

std::string WriterBinding::bind(const eprosima::fastrtps::rtps::InstanceHandle_t& writer, int robot) {
  const auto by_writer = robot_of_writer_.find(writer);
  if (by_writer != robot_of_writer_.end()) {
    if (by_writer->second == robot) return {};
    return "the writer of robot " + std::to_string(by_writer->second) + " sent a sample of robot " +
           std::to_string(robot);
  }
  if (writer_of_robot_.count(robot) > 0) return "robot " + std::to_string(robot) + " sent from a second writer";
  robot_of_writer_.emplace(writer, robot);
  writer_of_robot_.emplace(robot, writer);
  return {};
}

void WriterBinding::release(const eprosima::fastrtps::rtps::InstanceHandle_t& writer) {
  const auto by_writer = robot_of_writer_.find(writer);
  if (by_writer == robot_of_writer_.end()) return;
  writer_of_robot_.erase(by_writer->second);
  robot_of_writer_.erase(by_writer);
}

}  // namespace swarm::dds
