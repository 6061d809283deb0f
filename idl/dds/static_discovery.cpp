#include "idl/dds/static_discovery.hpp"

#include <algorithm>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include <fastrtps/attributes/PublisherAttributes.h>
#include <fastrtps/attributes/SubscriberAttributes.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include "idl/dds/dds_node.hpp"
#include "idl/dds/dds_setup.hpp"
#include "swarmPubSubTypes.h"

namespace swarm::dds {
namespace {

namespace xml = eprosima::fastrtps::xmlparser;
namespace rtps = eprosima::fastrtps;

/// User ids per robot in a lockstep plan: robot i's block starts at 16 (i + 1); block 0
/// is the world's own.
constexpr int kUserIdsPerRobot = 16;

const char* reliability_text(rtps::ReliabilityQosPolicyKind kind) {
  return kind == rtps::RELIABLE_RELIABILITY_QOS ? "RELIABLE_RELIABILITY_QOS" : "BEST_EFFORT_RELIABILITY_QOS";
}

const char* durability_text(rtps::DurabilityQosPolicyKind kind) {
  switch (kind) {
    case rtps::VOLATILE_DURABILITY_QOS: return "VOLATILE_DURABILITY_QOS";
    case rtps::TRANSIENT_LOCAL_DURABILITY_QOS: return "TRANSIENT_LOCAL_DURABILITY_QOS";
    case rtps::TRANSIENT_DURABILITY_QOS: return "TRANSIENT_DURABILITY_QOS";
    case rtps::PERSISTENT_DURABILITY_QOS: return "PERSISTENT_DURABILITY_QOS";
  }
  return "VOLATILE_DURABILITY_QOS";
}

const char* liveliness_text(rtps::LivelinessQosPolicyKind kind) {
  switch (kind) {
    case rtps::AUTOMATIC_LIVELINESS_QOS: return "AUTOMATIC_LIVELINESS_QOS";
    case rtps::MANUAL_BY_PARTICIPANT_LIVELINESS_QOS: return "MANUAL_BY_PARTICIPANT_LIVELINESS_QOS";
    case rtps::MANUAL_BY_TOPIC_LIVELINESS_QOS: return "MANUAL_BY_TOPIC_LIVELINESS_QOS";
  }
  return "AUTOMATIC_LIVELINESS_QOS";
}

/// The XML's lease: whole ms, or INF.
std::string lease_text(const rtps::Duration_t& lease) {
  if (lease == rtps::c_TimeInfinite) return "INF";
  const auto ms = static_cast<long long>(lease.seconds) * 1000 + lease.nanosec / 1000000;
  return std::to_string(std::max<long long>(ms, 1));
}

/// The QoS that matching compares, of a writer or reader profile, as the XML's elements.
template <class Qos>
void write_qos(std::ostringstream& out, const Qos& qos, const std::string& profile) {
  if (qos.m_ownership.kind != rtps::SHARED_OWNERSHIP_QOS) {
    throw std::runtime_error("static discovery: profile '" + profile + "' has exclusive ownership, which the plan " +
                             "does not describe");
  }
  out << "<reliabilityQos>" << reliability_text(qos.m_reliability.kind) << "</reliabilityQos>"
      << "<durabilityQos>" << durability_text(qos.m_durability.kind) << "</durabilityQos>"
      << "<livelinessQos kind=\"" << liveliness_text(qos.m_liveliness.kind) << "\" leaseDuration_ms=\""
      << lease_text(qos.m_liveliness.lease_duration) << "\"/>";
  for (const auto& name : qos.m_partition.getNames()) out << "<partitionQos>" << name << "</partitionQos>";
}

template <class PubSub>
PlannedEndpoint endpoint(const std::string& participant, const std::string& topic, bool writer,
                         const std::string& profile, int user_id) {
  PubSub type;
  return PlannedEndpoint{participant, topic, type.getName(), type.m_isGetKeyDefined, writer, profile,
                         static_cast<std::int16_t>(user_id)};
}

}  // namespace

void EndpointPlan::add(PlannedEndpoint e) {
  const std::string what = e.participant + "'s " + (e.writer ? "writer" : "reader") + " on " + e.topic;
  if (e.user_id < 1) {
    throw std::invalid_argument("static discovery: user id " + std::to_string(e.user_id) + " of " + what +
                                " is not 1..32767");
  }
  if (const auto it = index_of_id_.find(e.user_id); it != index_of_id_.end()) {
    const PlannedEndpoint& other = endpoints_[it->second];
    throw std::invalid_argument("static discovery: user id " + std::to_string(e.user_id) + " of " + what +
                                " is already " + other.participant + "'s on " + other.topic);
  }
  if (!index_of_key_.emplace(Key{e.participant, e.topic, e.writer}, endpoints_.size()).second) {
    throw std::invalid_argument("static discovery: " + what + " is planned twice");
  }
  index_of_id_.emplace(e.user_id, endpoints_.size());
  endpoints_.push_back(std::move(e));
}

const PlannedEndpoint* EndpointPlan::find(const std::string& participant, const std::string& topic,
                                          bool writer) const {
  const auto it = index_of_key_.find(Key{participant, topic, writer});
  return it == index_of_key_.end() ? nullptr : &endpoints_[it->second];
}

bool EndpointPlan::has_participant(const std::string& participant) const {
  return std::any_of(endpoints_.begin(), endpoints_.end(),
                     [&](const PlannedEndpoint& e) { return e.participant == participant; });
}

std::string EndpointPlan::static_edp_xml(const std::string& local) const {
  // Topics the local participant reads / writes: it needs the others' writers / readers there.
  std::set<std::string> local_reads, local_writes;
  for (const auto& e : endpoints_) {
    if (e.participant == local) (e.writer ? local_writes : local_reads).insert(e.topic);
  }
  // The others' endpoints that local can match, by participant.
  std::map<std::string, std::vector<const PlannedEndpoint*>> remote;
  for (const auto& e : endpoints_) {
    if (e.participant != local && (e.writer ? local_reads : local_writes).count(e.topic) > 0) {
      remote[e.participant].push_back(&e);
    }
  }
  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"utf-8\"?><staticdiscovery>";
  for (const auto& [participant, endpoints] : remote) {
    out << "<participant><name>" << participant << "</name>";
    for (const PlannedEndpoint* e : endpoints) {
      out << (e->writer ? "<writer>" : "<reader>") << "<userId>" << e->user_id << "</userId><topicName>" << e->topic
          << "</topicName><topicDataType>" << e->type << "</topicDataType><topicKind>"
          << (e->keyed ? "WITH_KEY" : "NO_KEY") << "</topicKind>";
      if (e->writer) {
        rtps::PublisherAttributes attributes;
        if (xml::XMLProfileManager::fillPublisherAttributes(e->profile, attributes, false) != xml::XMLP_ret::XML_OK) {
          throw std::runtime_error("static discovery: data_writer profile '" + e->profile + "' is not loaded");
        }
        write_qos(out, attributes.qos, e->profile);
        out << "</writer>";
      } else {
        rtps::SubscriberAttributes attributes;
        if (xml::XMLProfileManager::fillSubscriberAttributes(e->profile, attributes, false) != xml::XMLP_ret::XML_OK) {
          throw std::runtime_error("static discovery: data_reader profile '" + e->profile + "' is not loaded");
        }
        write_qos(out, attributes.qos, e->profile);
        out << "</reader>";
      }
    }
    out << "</participant>";
  }
  out << "</staticdiscovery>";
  return out.str();
}

EndpointPlan lockstep_endpoint_plan(int robots, bool coverage_relay) {
  if (robots < 1 || robots > kMaxStaticDiscoveryRobots) {
    throw std::invalid_argument("static discovery covers 1.." + std::to_string(kMaxStaticDiscoveryRobots) +
                                " robots, not " + std::to_string(robots));
  }
  using namespace swarm_dds;
  EndpointPlan plan;
  const std::string world = kWorldParticipantName;
  plan.add(endpoint<TickPubSubType>(world, kTickTopic, true, "world_writer", 1));
  plan.add(endpoint<CommandPubSubType>(world, kCommandTopic, false, "agent_reader", 2));
  plan.add(endpoint<RobotStatePubSubType>(world, kRobotStateTopic, false, alive_reader_profile(robots), 3));
  if (coverage_relay) {
    plan.add(endpoint<CoveragePubSubType>(world, kCoverageTopic, false, "agent_reader", 4));
    plan.add(endpoint<CoverageBundlePubSubType>(world, kCoverageRelayTopic, true, "world_writer", 5));
  }
  for (int i = 0; i < robots; ++i) {
    const int base = kUserIdsPerRobot * (i + 1);
    const std::string agent = agent_participant_name(i);
    plan.add(endpoint<SensingPubSubType>(world, sensing_topic(i), true, "world_writer", base));
    plan.add(endpoint<SensingPubSubType>(agent, sensing_topic(i), false, "world_reader", base + 1));
    plan.add(endpoint<RobotStatePubSubType>(agent, kRobotStateTopic, false, alive_reader_profile(robots), base + 2));
    plan.add(endpoint<RobotStatePubSubType>(agent, kRobotStateTopic, true, alive_writer_profile(robots), base + 3));
    if (coverage_relay) {
      plan.add(endpoint<CoverageBundlePubSubType>(agent, kCoverageRelayTopic, false, "world_reader", base + 4));
    } else {
      plan.add(endpoint<CoveragePubSubType>(agent, kCoverageTopic, false, "agent_reader", base + 4));
    }
    plan.add(endpoint<CoveragePubSubType>(agent, kCoverageTopic, true, "agent_writer", base + 5));
    plan.add(endpoint<TargetReportPubSubType>(agent, kTargetsTopic, false, "agent_reader", base + 6));
    plan.add(endpoint<TargetReportPubSubType>(agent, kTargetsTopic, true, "agent_writer", base + 7));
    plan.add(endpoint<CommandPubSubType>(agent, kCommandTopic, true, "agent_writer", base + 8));
    plan.add(endpoint<SnapshotPubSubType>(agent, kSnapshotTopic, true, "agent_writer", base + 9));
    plan.add(endpoint<SnapshotPubSubType>(agent, kSnapshotTopic, false, "agent_reader", base + 10));
  }
  return plan;
}

EndpointPlan endpoint_plan_for(int robots, bool wall_clock, bool coverage_relay) {
  if (!network().static_endpoints) return {};
  if (wall_clock) {
    throw std::invalid_argument("--static-discovery is for lockstep missions: on the wall clock the bridges, the "
                                "observer and the e-stop join, which the plan does not hold");
  }
  return lockstep_endpoint_plan(robots, coverage_relay);
}

}  // namespace swarm::dds
