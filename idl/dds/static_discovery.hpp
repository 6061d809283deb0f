#pragma once
/// Static endpoint discovery (Fast DDS's STATIC EDP): every participant knows the
/// endpoints of the others from a plan instead of learning them over the reliable
/// endpoint discovery (SEDP). The participants still find each other by PDP, and each
/// announces in its participant data which of its planned endpoints exist (user id and
/// entity id, format v1_Reduced). This removes the SEDP traffic, about 2 N^2 x endpoints
/// reliable messages, that collapses on a 2-core host past ~120 participants
/// (docs/hosts.md, "Scale on one host").
///
/// What Fast DDS 2.9.1 needs (read in EDPStatic.cpp and XMLEndpointParser.cpp, v2.9.1):
/// every endpoint sets a user id (1..32767) that is unique in the whole description, for
/// the remote side looks an endpoint up by its user id alone; the description gives its
/// topic, type, key kind, reliability, durability and liveliness, which the matching
/// compares with the local endpoint's as SEDP's data would be.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <tuple>
#include <vector>

namespace swarm::dds {

/// One endpoint of a plan.
struct PlannedEndpoint {
  std::string participant;  ///< the participant's name (DomainParticipantQos::name)
  std::string topic;
  std::string type;         ///< the registered type name, e.g. "swarm_dds::Coverage"
  bool keyed = false;       ///< the type has a @key (WITH_KEY)
  bool writer = false;
  std::string profile;      ///< its data_writer / data_reader profile in deploy/qos
  std::int16_t user_id = 0; ///< unique in the plan, 1..32767
};

/// Every endpoint that the participants of one mission may create.
class EndpointPlan {
 public:
  /// @throws std::invalid_argument if `endpoint.user_id` is not 1..32767 or already used,
  ///         or its participant already has an endpoint of that direction on that topic.
  void add(PlannedEndpoint endpoint);
  /// The endpoint of `participant` on `topic` (writer or reader), or null.
  const PlannedEndpoint* find(const std::string& participant, const std::string& topic, bool writer) const;
  bool has_participant(const std::string& participant) const;
  bool empty() const { return endpoints_.empty(); }
  const std::vector<PlannedEndpoint>& endpoints() const { return endpoints_; }

  /// Fast DDS's static discovery XML for `local`: the endpoints of the other participants
  /// on the topics that `local` has an endpoint of the other direction on (so each
  /// process keeps only what it can match). QoS come from the loaded XML profiles
  /// (load_profiles must have run).
  /// @throws std::runtime_error naming a profile that is not loaded.
  std::string static_edp_xml(const std::string& local) const;

 private:
  /// (participant, topic, writer)
  using Key = std::tuple<std::string, std::string, bool>;
  std::vector<PlannedEndpoint> endpoints_;
  std::map<std::int16_t, std::size_t> index_of_id_;
  std::map<Key, std::size_t> index_of_key_;
};

/// Robots a lockstep plan can hold: user ids are 16 per robot below 32768.
inline constexpr int kMaxStaticDiscoveryRobots = 2046;

/// The endpoints of a lockstep mission's world ("swarm_world") and agents
/// ("swarm_agent_I"), as world/world_node.cpp and agent/agent_node.cpp create them:
/// - the world: robot i's sensing writer, the tick writer, the command and robot_state
///   readers;
/// - agent i: its sensing reader, robot_state, coverage and targets readers and writers,
///   the command writer, and the snapshot writer and reader it makes when needed.
/// With `coverage_relay` (Lockstep.coverage_relay) the world also reads the coverage
/// deltas and writes the bundles, and each agent reads the bundles instead of the deltas.
/// @throws std::invalid_argument if `robots` is not 1..kMaxStaticDiscoveryRobots.
EndpointPlan lockstep_endpoint_plan(int robots, bool coverage_relay = false);

/// The plan of this process's world or agent: lockstep_endpoint_plan(robots, coverage_relay) when the
/// network options ask for static discovery (--static-discovery), else an empty plan.
/// @throws std::invalid_argument with static discovery on the wall clock (bridges,
///         observers and the e-stop are not planned), or past kMaxStaticDiscoveryRobots.
EndpointPlan endpoint_plan_for(int robots, bool wall_clock, bool coverage_relay = false);

}  // namespace swarm::dds
