#pragma once
/// Who may speak for which robot: the writer of a sample, told by its participant id
/// (plain DDS) or by its authenticated partition (DDS-Security, docs/security.md).
#include <fastdds/rtps/common/Guid.h>
#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>

#include <map>
#include <string>
#include <vector>

#include "common/participant_ids.hpp"

namespace swarm::dds {

/// The RTPS participant id a writer belongs to (bytes 8..11 of its GUID prefix, which
/// Fast DDS 2.9 fills with the participant id, little-endian).
int participant_id_of(const eprosima::fastrtps::rtps::InstanceHandle_t& writer);

/// The writer's participant is Fast DDS's (RTPS vendor id 1.15, the first two bytes of
/// its GUID prefix): only then does participant_id_of mean anything.
bool written_by_fast_dds(const eprosima::fastrtps::rtps::InstanceHandle_t& writer);

/// DDS-Security (idl/dds/security.hpp): the partition a writer publishes in. Each
/// participant's permissions let it publish only in the partition of its enclave's name,
/// and its remote peers check that when they match its writers, so the partition names
/// the authenticated participant behind the writer. This process's own writers have the
/// partition of their participant's enclave. Thread-safe.
/// @returns the partition, or empty if the writer is not known, publishes in none or in
///          several, or changed its partition after it was first seen.
std::string writer_partition(const eprosima::fastrtps::rtps::InstanceHandle_t& writer);
/// A remote writer as discovered (`partitions` of its publisher), changed or removed.
void note_remote_writer(const eprosima::fastrtps::rtps::GUID_t& writer, const std::vector<std::string>& partitions,
                        eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERY_STATUS status);
/// This process's participant of GUID prefix `prefix` publishes in partition `enclave`.
void note_local_participant(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix, const std::string& enclave);

/// Which writer speaks for which robot, on one topic. Participant ids being fixed
/// (world_participant_id, agent_participant_id, bridge_participant_id below), only a
/// writer of the speaker's own participant may: robot i's agent, the world, or robot i's
/// bridge. Of those, the first writer a robot's id comes from owns it, and a sample of
/// that id from another writer, or of another id from that writer, is refused. A robot
/// bridge built on another DDS (whose GUID prefix holds no participant id) is taken on
/// first use (trust on first use: without DDS Security no sender can be proven).
/// Under DDS-Security, GUIDs no longer carry participant ids (PKI-DH derives them from the
/// certificate): the writer's partition (writer_partition) names its participant instead,
/// and a writer without one speaks for nobody.
/// Not thread-safe: used from the node's own thread.
class WriterBinding {
 public:
  /// Whose participant writes the robots' samples on this topic: robot i's agent, the
  /// world, robot i's bridge, or (sensing) the world or robot i's bridge.
  enum class Speaker { kAgent, kWorld, kBridge, kWorldOrBridge };
  /// `robots`: the mission's robot count, which places the bridges' participant ids.
  explicit WriterBinding(Speaker speaker = Speaker::kAgent, int robots = 0) : speaker_(speaker), robots_(robots) {}

  /// @returns empty if `writer` may speak for `robot` (binding both on first use), else why not
  std::string claim(const eprosima::fastrtps::rtps::InstanceHandle_t& writer, int robot);
  /// Forgets `writer` (it was unmatched): its robot's id may be claimed again, by the
  /// writer of a restarted process.
  void release(const eprosima::fastrtps::rtps::InstanceHandle_t& writer);

 private:
  /// The first writer of a robot's id owns it. @returns empty, or why `writer` may not.
  std::string bind(const eprosima::fastrtps::rtps::InstanceHandle_t& writer, int robot);

  Speaker speaker_;
  int robots_;
  std::map<eprosima::fastrtps::rtps::InstanceHandle_t, int> robot_of_writer_;
  std::map<int, eprosima::fastrtps::rtps::InstanceHandle_t> writer_of_robot_;
};

}  // namespace swarm::dds
