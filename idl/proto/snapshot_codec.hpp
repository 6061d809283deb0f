#pragma once
/// ReplicaSnapshot to and from the bytes of snapshot.proto, for the DDS topic
/// swarm/snapshot. Decoding checks what the bytes can get wrong on their own (format,
/// ranges of ids and counters, finite numbers); AgentCore::restore checks the fit with
/// the mission.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/messages.hpp"

namespace swarm {

/// Serialized snapshot.proto Replica.
std::vector<std::uint8_t> encode_snapshot(const ReplicaSnapshot& snapshot);

struct DecodedSnapshot {
  std::optional<ReplicaSnapshot> value;
  /// Why it was refused (empty when `value` is set).
  std::string error;
};
/// @param robots the mission's robot count (ids must be below it)
DecodedSnapshot decode_snapshot(const std::vector<std::uint8_t>& bytes, int robots);

}  // namespace swarm
