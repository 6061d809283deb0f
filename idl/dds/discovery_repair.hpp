// What a participant's user data tells its peers while discovery is incomplete: the
// peers it still lacks, so that they announce themselves anew. Fast DDS 2.9.1 can lose a
// participant announcement for good: in 200-agent runs on one host, pairs of
// participants received each other's announcement every 2.5 s for 10 minutes and never
// discovered each other (docs/hosts.md). A new announcement (a new sequence number) is
// read again; a user-data change makes one (DomainParticipant::set_qos).
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace swarm::dds {

/// Peers a request names at most (the user data goes in every announcement).
inline constexpr std::size_t kMaxRepairNames = 32;
/// A node asks once no participant was discovered or lost for this long: while discovery
/// still makes progress, new announcements would only add to its traffic.
inline constexpr std::chrono::seconds kRepairQuiet{30};
/// And again at most this often, while it still lacks peers.
inline constexpr std::chrono::seconds kRepairPeriod{30};
/// A participant answers asks at most this often (asks that come meanwhile share one).
inline constexpr std::chrono::seconds kRepairAnswerGap{2};

/// When a waiting node asks (tests shorten it).
struct RepairTiming {
  std::chrono::milliseconds quiet = kRepairQuiet;
  std::chrono::milliseconds period = kRepairPeriod;
};

struct RepairRequest {
  /// Rises with every announcement the participant makes anew: peers answer each once.
  std::uint32_t generation = 0;
  /// Participant names; empty: a participant that lacks nobody.
  std::vector<std::string> lacking;
};

/// The user data for `request`: "swarm-repair/1 <generation> <name>...", at most
/// kMaxRepairNames names (the first ones).
/// @throws std::invalid_argument if a name is empty or holds a space.
std::vector<std::uint8_t> encode_repair_request(const RepairRequest& request);

/// The request in a peer's user data, or none if it holds none (any other user data).
std::optional<RepairRequest> decode_repair_request(const std::vector<std::uint8_t>& user_data);

/// Whether `request` asks the participant `name` to announce itself anew.
bool names(const RepairRequest& request, const std::string& name);

}  // namespace swarm::dds
