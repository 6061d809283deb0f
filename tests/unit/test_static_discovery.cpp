// Static endpoint discovery (idl/dds/static_discovery.hpp): the plan, the XML Fast DDS
// reads from it, and participants that match by it alone.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <set>
#include <stdexcept>
#include <thread>

#include <fastrtps/attributes/PublisherAttributes.h>
#include <fastrtps/attributes/SubscriberAttributes.h>
#include <fastrtps/xmlparser/XMLEndpointParser.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <fastdds/rtps/builtin/data/ReaderProxyData.h>
#include <fastdds/rtps/builtin/data/WriterProxyData.h>
#include <tinyxml2.h>

#include "deploy/domain_hygiene.hpp"
#include "common/discovery_timing.hpp"
#include "deploy/host_plan.hpp"
#include "idl/dds/dds_node.hpp"
#include "idl/dds/dds_setup.hpp"
#include "idl/dds/static_discovery.hpp"
#include "swarmPubSubTypes.h"

namespace swarm {
namespace {

namespace xml = eprosima::fastrtps::xmlparser;

/// A domain no other test or process test uses, locked as swarm_launch locks one.
constexpr int kTestDomain = 175;

void load_test_profiles() { dds::load_profiles(std::string(SWARM_SOURCE_DIR) + "/deploy/qos/swarm_profiles.xml"); }

TEST(StaticDiscovery, PlanHoldsEveryEndpointOnceWithUniqueIds) {
  const dds::EndpointPlan plan = dds::lockstep_endpoint_plan(3);
  // The world: tick, command, robot_state, one sensing writer per robot; 10 per agent.
  EXPECT_EQ(plan.endpoints().size(), 3u + 3u + 3u * 10u);
  std::set<int> ids;
  for (const auto& e : plan.endpoints()) {
    EXPECT_GE(e.user_id, 1);
    EXPECT_TRUE(ids.insert(e.user_id).second) << e.user_id;
  }
  const dds::PlannedEndpoint* sensing = plan.find("swarm_world", dds::sensing_topic(2), true);
  ASSERT_NE(sensing, nullptr);
  EXPECT_TRUE(sensing->keyed);
  EXPECT_EQ(sensing->type, swarm_dds::SensingPubSubType().getName());
  const dds::PlannedEndpoint* tick = plan.find("swarm_world", dds::kTickTopic, true);
  ASSERT_NE(tick, nullptr);
  EXPECT_FALSE(tick->keyed);  // Tick has no @key
  EXPECT_EQ(plan.find("swarm_agent_1", dds::sensing_topic(2), false), nullptr);
  EXPECT_TRUE(plan.has_participant("swarm_agent_2"));
  EXPECT_FALSE(plan.has_participant("swarm_agent_3"));
}

TEST(StaticDiscovery, RelayPlanHasTheWorldReadDeltasAndTheAgentsReadBundles) {
  const dds::EndpointPlan plan = dds::lockstep_endpoint_plan(3, true);
  // Two more of the world's (the delta reader, the bundle writer); each agent's coverage
  // reader becomes a bundle reader.
  EXPECT_EQ(plan.endpoints().size(), 3u + 2u + 3u + 3u * 10u);
  std::set<int> ids;
  for (const auto& e : plan.endpoints()) EXPECT_TRUE(ids.insert(e.user_id).second) << e.user_id;
  EXPECT_NE(plan.find("swarm_world", dds::kCoverageTopic, false), nullptr);
  const dds::PlannedEndpoint* bundles = plan.find("swarm_world", dds::kCoverageRelayTopic, true);
  ASSERT_NE(bundles, nullptr);
  EXPECT_FALSE(bundles->keyed);
  EXPECT_EQ(bundles->type, swarm_dds::CoverageBundlePubSubType().getName());
  EXPECT_NE(plan.find("swarm_agent_1", dds::kCoverageRelayTopic, false), nullptr);
  EXPECT_EQ(plan.find("swarm_agent_1", dds::kCoverageTopic, false), nullptr);
  EXPECT_NE(plan.find("swarm_agent_1", dds::kCoverageTopic, true), nullptr);
}

TEST(StaticDiscovery, PlanRefusesWhatFastDdsCannotTell) {
  EXPECT_THROW(dds::lockstep_endpoint_plan(0), std::invalid_argument);
  EXPECT_THROW(dds::lockstep_endpoint_plan(dds::kMaxStaticDiscoveryRobots + 1), std::invalid_argument);
  EXPECT_NO_THROW(dds::lockstep_endpoint_plan(dds::kMaxStaticDiscoveryRobots));
  dds::EndpointPlan plan;
  plan.add({"a", "t", "T", false, true, "world_writer", 7});
  // Fast DDS looks an endpoint up by its user id alone: one id, one endpoint.
  EXPECT_THROW(plan.add({"b", "u", "T", false, false, "world_reader", 7}), std::invalid_argument);
  EXPECT_THROW(plan.add({"a", "t", "T", false, true, "world_writer", 8}), std::invalid_argument);
  EXPECT_THROW(plan.add({"a", "v", "T", false, true, "world_writer", 0}), std::invalid_argument);
}

TEST(StaticDiscovery, XmlHoldsWhatTheLocalParticipantCanMatchAndFastDdsReadsIt) {
  load_test_profiles();
  const dds::EndpointPlan plan = dds::lockstep_endpoint_plan(3);
  const std::string text = plan.static_edp_xml("swarm_agent_0");
  tinyxml2::XMLDocument doc;
  ASSERT_EQ(doc.Parse(text.c_str()), tinyxml2::XML_SUCCESS) << text.substr(0, 400);
  xml::XMLEndpointParser parser;
  ASSERT_EQ(parser.loadXMLNode(doc), xml::XMLP_ret::XML_OK);
  for (const auto& e : plan.endpoints()) {
    eprosima::fastrtps::rtps::WriterProxyData* w = nullptr;
    eprosima::fastrtps::rtps::ReaderProxyData* r = nullptr;
    const bool found = e.writer ? parser.lookforWriter(e.participant.c_str(), e.user_id, &w) == xml::XMLP_ret::XML_OK
                                : parser.lookforReader(e.participant.c_str(), e.user_id, &r) == xml::XMLP_ret::XML_OK;
    // Agent 0 needs the others' endpoints that it can match, never its own.
    const bool wanted = e.participant != "swarm_agent_0" && plan.find("swarm_agent_0", e.topic, !e.writer) != nullptr;
    EXPECT_EQ(found, wanted) << e.participant << " " << e.topic << (e.writer ? " writer" : " reader");
    if (!found) continue;
    // Of the world's writers only robot 0's sensing writer.
    if (e.participant == "swarm_world" && e.writer) {
      EXPECT_EQ(e.topic, dds::sensing_topic(0));
    }
    if (e.writer) {
      EXPECT_EQ(std::string(w->topicName()), e.topic);
      EXPECT_EQ(std::string(w->typeName()), e.type);
      // The lease that the robot_state reader watches comes from the profile.
      if (e.profile == "agent_alive_writer") {
        EXPECT_EQ(w->m_qos.m_liveliness.kind, eprosima::fastrtps::MANUAL_BY_TOPIC_LIVELINESS_QOS);
        EXPECT_LT(w->m_qos.m_liveliness.lease_duration.seconds, 10);
      }
      EXPECT_EQ(w->m_qos.m_reliability.kind, eprosima::fastrtps::RELIABLE_RELIABILITY_QOS);
      EXPECT_EQ(w->m_qos.m_durability.kind, eprosima::fastrtps::TRANSIENT_LOCAL_DURABILITY_QOS);
    } else {
      EXPECT_EQ(std::string(r->topicName()), e.topic);
    }
  }
}

TEST(StaticDiscovery, XmlNamesAProfileThatIsNotLoaded) {
  load_test_profiles();
  dds::EndpointPlan plan;
  plan.add({"a", "t", "T", false, true, "no_such_profile", 1});
  plan.add({"b", "t", "T", false, false, "world_reader", 2});
  try {
    (void)plan.static_edp_xml("b");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_profile"), std::string::npos) << e.what();
  }
}

/// Participants of a 2-robot plan, each with some of its planned endpoints.
TEST(StaticDiscovery, ParticipantsMatchByThePlanAlone) {
  const DomainLock lock(kTestDomain);
  load_test_profiles();
  dds::NetworkOptions options;
  options.static_endpoints = true;
  dds::set_network(options);
  const dds::EndpointPlan plan = dds::lockstep_endpoint_plan(2);
  using namespace swarm_dds;
  auto world = std::make_unique<dds::Participant>(kTestDomain, "swarm_world", 0, 3, nullptr, &plan);
  auto* sensing_1 = world->writer(world->topic<SensingPubSubType>(dds::sensing_topic(1)), "world_writer");
  auto* states = world->reader(world->topic<RobotStatePubSubType>(dds::kRobotStateTopic), "agent_alive_reader", nullptr);
  // Not planned, or planned with another profile: refused, naming it.
  try {
    world->writer(world->topic<CoveragePubSubType>(dds::kCoverageTopic), "agent_writer");
    FAIL() << "a writer that is not planned was made";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("swarm/coverage"), std::string::npos) << e.what();
  }
  EXPECT_THROW(world->writer(world->topic<TickPubSubType>(dds::kTickTopic), "agent_writer"), std::runtime_error);
  EXPECT_THROW(dds::Participant(kTestDomain, "swarm_agent_9", 10, 3, nullptr, &plan), std::runtime_error);
  world->enable();  // with a plan a participant starts disabled: nothing would match

  struct Agent {
    std::unique_ptr<dds::Participant> participant;
    eprosima::fastdds::dds::DataReader* coverage_reader;
    eprosima::fastdds::dds::DataWriter* coverage_writer;
    eprosima::fastdds::dds::DataWriter* state_writer;
    eprosima::fastdds::dds::DataReader* sensing_reader = nullptr;
  };
  std::vector<Agent> agents;
  for (int i = 0; i < 2; ++i) {
    auto p = std::make_unique<dds::Participant>(kTestDomain, "swarm_agent_" + std::to_string(i), i + 1, 3, nullptr, &plan);
    auto* coverage = p->topic<CoveragePubSubType>(dds::kCoverageTopic);
    Agent a{nullptr, p->reader(coverage, "agent_reader", nullptr), p->writer(coverage, "agent_writer"),
            p->writer(p->topic<RobotStatePubSubType>(dds::kRobotStateTopic), "agent_alive_writer")};
    a.sensing_reader = p->reader(p->topic<SensingPubSubType>(dds::sensing_topic(i)), "world_reader", nullptr);
    p->enable();
    a.participant = std::move(p);
    agents.push_back(std::move(a));
  }
  // Every count checked below: each side of a pair matches on its own time.
  auto settled = [&] {
    return dds::matched_writers(agents[0].coverage_reader) == 2 && dds::matched_writers(agents[1].coverage_reader) == 2 &&
           dds::matched_readers(agents[0].coverage_writer) == 2 && dds::matched_writers(states) == 2 &&
           dds::matched_readers(agents[0].state_writer) == 1 && dds::matched_writers(agents[1].sensing_reader) == 1 &&
           dds::matched_readers(sensing_1) == 1;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline && !settled()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  // Each coverage reader matches both agents' writers, its own participant's too.
  EXPECT_EQ(dds::matched_writers(agents[0].coverage_reader), 2);
  EXPECT_EQ(dds::matched_writers(agents[1].coverage_reader), 2);
  EXPECT_EQ(dds::matched_readers(agents[0].coverage_writer), 2);
  EXPECT_EQ(dds::matched_writers(states), 2);
  EXPECT_EQ(dds::matched_readers(agents[0].state_writer), 1);  // the world's reader (agents have none here)
  // Robot 1's sensing writer reaches robot 1's reader only.
  EXPECT_EQ(dds::matched_writers(agents[1].sensing_reader), 1);
  EXPECT_EQ(dds::matched_writers(agents[0].sensing_reader), 0);
  EXPECT_EQ(dds::matched_readers(sensing_1), 1);
  // An endpoint made later (the snapshot writer at a hand-over) is announced and matched.
  auto* snapshot_reader = agents[1].participant->reader(
      agents[1].participant->topic<SnapshotPubSubType>(dds::kSnapshotTopic), "agent_reader", nullptr);
  auto* snapshot_writer = agents[0].participant->writer(
      agents[0].participant->topic<SnapshotPubSubType>(dds::kSnapshotTopic), "agent_writer");
  const auto later = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < later &&
         (dds::matched_writers(snapshot_reader) < 1 || dds::matched_readers(snapshot_writer) < 1)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(dds::matched_writers(snapshot_reader), 1);
  EXPECT_EQ(dds::matched_readers(snapshot_writer), 1);
  agents.clear();
  world.reset();
  dds::set_network(dds::NetworkOptions{});
}

/// The robots' liveliness profiles hold the lease robot_liveliness_for names, which the
/// agents' assertions keep alive with room for lost ones.
TEST(RobotLiveliness, ProfilesHoldTheLeaseOfTheMissionSize) {
  load_test_profiles();
  namespace xml = eprosima::fastrtps::xmlparser;
  for (int robots : {1, kMaxRobotsForShortLiveliness, kMaxRobotsForShortLiveliness + 1, 200}) {
    const LivelinessTiming timing = robot_liveliness_for(robots);
    EXPECT_LE(timing.assert_s * 2, timing.lease_s) << robots;
    eprosima::fastrtps::PublisherAttributes writer;
    eprosima::fastrtps::SubscriberAttributes reader;
    ASSERT_EQ(xml::XMLProfileManager::fillPublisherAttributes(dds::alive_writer_profile(robots), writer, false),
              xml::XMLP_ret::XML_OK);
    ASSERT_EQ(xml::XMLProfileManager::fillSubscriberAttributes(dds::alive_reader_profile(robots), reader, false),
              xml::XMLP_ret::XML_OK);
    for (const auto* liveliness : {&writer.qos.m_liveliness, &reader.qos.m_liveliness}) {
      EXPECT_EQ(liveliness->kind, eprosima::fastrtps::MANUAL_BY_TOPIC_LIVELINESS_QOS) << robots;
      EXPECT_DOUBLE_EQ(static_cast<double>(liveliness->lease_duration.to_ns()) * 1e-9, timing.lease_s) << robots;
    }
  }
  EXPECT_DOUBLE_EQ(robot_liveliness_for(200).lease_s, 10.0);
  EXPECT_DOUBLE_EQ(robot_liveliness_for(kMaxRobotsForShortLiveliness).lease_s, 1.0);
}

TEST(StaticDiscovery, LauncherTakesItPastTheUnicastRangeOnThisHost) {
  StaticDiscoveryCase mission;
  mission.robots = 119;  // participant ids 0..119: all within the initial peers' range
  EXPECT_FALSE(use_static_discovery("auto", mission));
  EXPECT_TRUE(use_static_discovery("on", mission));
  mission.robots = 120;
  EXPECT_TRUE(use_static_discovery("auto", mission));
  EXPECT_FALSE(use_static_discovery("off", mission));
  StaticDiscoveryCase lan = mission;  // placed by a manifest: chosen only on request
  lan.discovery = DiscoveryProfile::kLan;
  lan.manifest = true;
  EXPECT_FALSE(use_static_discovery("auto", lan));
  EXPECT_TRUE(use_static_discovery("on", lan));
  // What the plan does not hold: bridges and observers, agents that wait for a mission,
  // clients of a discovery server.
  StaticDiscoveryCase wall = mission, awaiting = mission, server = mission;
  wall.wall_clock = true;
  awaiting.await_agents = true;
  server.discovery = DiscoveryProfile::kDiscoveryServer;
  for (const StaticDiscoveryCase& uncovered : {wall, awaiting, server}) {
    EXPECT_FALSE(use_static_discovery("auto", uncovered));
    EXPECT_THROW(use_static_discovery("on", uncovered), std::invalid_argument);
  }
  EXPECT_THROW(use_static_discovery("yes", mission), std::invalid_argument);
}

}  // namespace
}  // namespace swarm
