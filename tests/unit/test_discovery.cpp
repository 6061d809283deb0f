// DDS discovery on this host between real participants: ids past the initial peers'
// range of 0..119 (common/participant_ids.hpp) find each other on loopback.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "common/participant_ids.hpp"
#include "deploy/domain_hygiene.hpp"
#include "idl/dds/dds_node.hpp"
#include "idl/dds/dds_setup.hpp"
#include "idl/dds/discovery_repair.hpp"
#include "swarmPubSubTypes.h"

namespace swarm {
namespace {

/// A domain of its own (and the next one, whose ports ids past 119 take), locked as
/// swarm_launch locks it, so no process test on this host shares it.
constexpr int kTestDomain = 170;

/// One participant with a writer and a reader of one topic.
struct Node {
  Node(const std::string& name, int id, int participants)
      : participant(kTestDomain, name, id, participants),
        topic(participant.topic<swarm_dds::TickPubSubType>("swarm_test/discovery")),
        writer(participant.writer(topic, "world_writer")),
        reader(participant.reader(topic, "world_reader", nullptr)) {}
  dds::Participant participant;
  eprosima::fastdds::dds::Topic* topic;
  eprosima::fastdds::dds::DataWriter* writer;
  eprosima::fastdds::dds::DataReader* reader;
};

TEST(Discovery, ParticipantsPastId119FindEachOtherOnLoopback) {
  const DomainLock lock(kTestDomain);
  const DomainLock next_lock(kTestDomain + 1);
  dds::load_profiles(std::string(SWARM_SOURCE_DIR) + "/deploy/qos/swarm_profiles.xml");
  dds::set_network(dds::NetworkOptions{});
  // A mission of 122 participants (ids 0..121): 120 and 121 are both past the range
  // that the profile's initial peer 127.0.0.1 reaches.
  constexpr int kParticipants = 122;
  ASSERT_EQ(ids_past_unicast_range(kParticipants).first, 120);
  ASSERT_EQ(ids_past_unicast_range(kParticipants).last, 121);
  const auto a = std::make_unique<Node>("past_119_a", 120, kParticipants);
  const auto b = std::make_unique<Node>("past_119_b", 121, kParticipants);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline &&
         (dds::matched_writers(a->reader) < 2 || dds::matched_writers(b->reader) < 2)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  // Each reader matches its own participant's writer and the other's.
  EXPECT_EQ(dds::matched_writers(a->reader), 2);
  EXPECT_EQ(dds::matched_writers(b->reader), 2);
}

/// The roster knows a remote participant by name while it is there, and forgets it when
/// it leaves (removed, not dropped by its lease).
TEST(Discovery, RosterKnowsWhoIsThere) {
  const DomainLock lock(kTestDomain);
  dds::load_profiles(std::string(SWARM_SOURCE_DIR) + "/deploy/qos/swarm_profiles.xml");
  dds::set_network(dds::NetworkOptions{});
  dds::ParticipantRoster roster;
  dds::Participant listening(kTestDomain, "roster_a", 1, 3, &roster);
  auto other = std::make_unique<dds::Participant>(kTestDomain, "roster_b", 2, 3);
  auto wait_for = [&](std::size_t known) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::chrono::steady_clock::now() < deadline && roster.known() != known) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  };
  wait_for(1);
  EXPECT_EQ(roster.known(), 1u);
  EXPECT_EQ(roster.unknown_of({"roster_b", "roster_c"}), std::vector<std::string>{"roster_c"});
  other.reset();
  wait_for(0);
  EXPECT_EQ(roster.known(), 0u);
  EXPECT_EQ(roster.unknown_of({"roster_b"}), std::vector<std::string>{"roster_b"});
  EXPECT_EQ(roster.dropped_by_lease(), 0u);
}

TEST(DiscoveryRepair, RequestsRoundTripAndOtherUserDataIsNone) {
  const dds::RepairRequest request{7, {"swarm_agent_3", "swarm_world"}};
  const auto decoded = dds::decode_repair_request(dds::encode_repair_request(request));
  ASSERT_TRUE(decoded);
  EXPECT_EQ(decoded->generation, 7u);
  EXPECT_EQ(decoded->lacking, request.lacking);
  EXPECT_TRUE(dds::names(*decoded, "swarm_world"));
  EXPECT_FALSE(dds::names(*decoded, "swarm_agent_33"));
  const auto empty = dds::decode_repair_request(dds::encode_repair_request({3, {}}));
  ASSERT_TRUE(empty);
  EXPECT_TRUE(empty->lacking.empty());
  // At most kMaxRepairNames names, the first ones.
  dds::RepairRequest many{1, {}};
  for (int i = 0; i < 40; ++i) many.lacking.push_back(agent_participant_name(i));
  const auto first = dds::decode_repair_request(dds::encode_repair_request(many));
  ASSERT_TRUE(first);
  ASSERT_EQ(first->lacking.size(), dds::kMaxRepairNames);
  EXPECT_EQ(first->lacking.back(), agent_participant_name(static_cast<int>(dds::kMaxRepairNames) - 1));
  for (const std::string text : {"", "hello", "swarm-repair/1", "swarm-repair/1 x a", "swarm-repair/1 -1 a",
                                 "swarm-repair/1 4294967296 a", "swarm-repair/2 1 a"}) {
    EXPECT_FALSE(dds::decode_repair_request(std::vector<std::uint8_t>(text.begin(), text.end()))) << text;
  }
  EXPECT_THROW(dds::encode_repair_request({1, {"two words"}}), std::invalid_argument);
  EXPECT_THROW(dds::encode_repair_request({1, {""}}), std::invalid_argument);
}

/// A asks for B before B exists; B, on discovering A, reads the request that names it and
/// announces itself anew, once; when A withdraws its request nobody answers it.
TEST(DiscoveryRepair, ANamedPeerAnnouncesAnewOnce) {
  const DomainLock lock(kTestDomain);
  dds::load_profiles(std::string(SWARM_SOURCE_DIR) + "/deploy/qos/swarm_profiles.xml");
  dds::set_network(dds::NetworkOptions{});
  dds::ParticipantRoster roster_a;
  dds::ParticipantRoster roster_b;
  dds::Participant a(kTestDomain, "repair_a", 1, 3, &roster_a);
  const dds::RepairTiming now{std::chrono::milliseconds(0), std::chrono::milliseconds(0)};
  EXPECT_EQ(a.mend_discovery({"repair_b", "repair_c"}, now), (std::vector<std::string>{"repair_b", "repair_c"}));
  EXPECT_TRUE(a.mend_discovery({"repair_b"}, dds::RepairTiming{std::chrono::milliseconds(0), std::chrono::hours(1)})
                  .empty())
      << "asked again within the period";
  EXPECT_TRUE(a.mend_discovery({"repair_b"}, dds::RepairTiming{std::chrono::hours(1), std::chrono::milliseconds(0)})
                  .empty())
      << "asked while discovery was not quiet";
  EXPECT_EQ(a.announced_anew(), 1u);
  dds::Participant b(kTestDomain, "repair_b", 2, 3, &roster_b);
  auto wait_until = [](auto done) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::chrono::steady_clock::now() < deadline && !done()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  };
  wait_until([&] { return b.announced_anew() >= 1 && roster_a.known() == 1; });
  EXPECT_EQ(roster_b.asks(), 1u);
  EXPECT_EQ(b.announced_anew(), 1u);
  EXPECT_EQ(roster_a.asks(), 0u) << "b's answer asks for nobody";
  a.discovery_complete();
  EXPECT_EQ(a.announced_anew(), 2u);
  std::this_thread::sleep_for(std::chrono::seconds(1));  // time for b to hear it (and not answer)
  EXPECT_EQ(roster_b.asks(), 1u);
  EXPECT_EQ(b.announced_anew(), 1u);
  a.discovery_complete();  // nothing asked any more: no new announcement
  EXPECT_EQ(a.announced_anew(), 2u);
}

}  // namespace
}  // namespace swarm
