// The host manifest (swarm_launch --hosts) and the host plan made from it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "common/discovery_timing.hpp"
#include "common/participant_ids.hpp"
#include "common/progress_ticker.hpp"
#include "deploy/domain_hygiene.hpp"
#include "deploy/host_plan.hpp"
#include "idl/proto/host_manifest_loader.hpp"

namespace swarm {
namespace {

const char* kThreeHosts = R"(host { name: "w" address: "10.0.0.1" command_prefix: "ip netns exec h0 sh -c" }
host { name: "a" address: "10.0.0.2" ssh: "robot@a.local" }
host { name: "b" address: "10.0.0.3" command_prefix: "ip netns exec h2 sh -c" bin_dir: "/opt/swarm/bin" }
world: "w"
agents { host: "a" robots: "0-2" }
agents { host: "b" robots: "3,4" }
discovery_server: "w"
)";

std::string error_of(const std::string& text, int robots) {
  try {
    parse_host_manifest(text, "m.pbtxt", robots);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(HostManifest, ReadsHostsPlacementAndAccess) {
  const HostManifest m = parse_host_manifest(kThreeHosts, "m.pbtxt", 5);
  ASSERT_EQ(m.hosts.size(), 3u);
  EXPECT_EQ(m.world_host, "w");
  EXPECT_EQ(m.robots_on("a"), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(m.robots_on("b"), (std::vector<int>{3, 4}));
  EXPECT_EQ(m.host("w").prefix, (std::vector<std::string>{"ip", "netns", "exec", "h0", "sh", "-c"}));
  EXPECT_EQ(m.host("a").prefix.front(), "ssh");
  EXPECT_EQ(m.host("a").prefix.back(), "robot@a.local");
  EXPECT_EQ(m.host("b").bin_dir, "/opt/swarm/bin");
  // Every host has an address and none says otherwise: lan.
  EXPECT_EQ(m.discovery, DiscoveryProfile::kLan);
  EXPECT_FALSE(m.discovery_given);
}

TEST(HostManifest, ErrorsNameTheLineAndWhat) {
  std::string text = kThreeHosts;
  EXPECT_NE(error_of(text, 6).find("robot 5 has no host"), std::string::npos) << error_of(text, 6);
  EXPECT_NE(error_of(text, 4).find("m.pbtxt:6: robot 4 is out of range"), std::string::npos) << error_of(text, 4);
  const std::string twice = std::string(kThreeHosts) + "agents { host: \"w\" robots: \"2\" }\n";
  EXPECT_NE(error_of(twice, 5).find("m.pbtxt:8: robot 2 is placed twice"), std::string::npos) << error_of(twice, 5);
  const std::string unknown = "host { name: \"w\" local: true }\nworld: \"x\"\nagents { host: \"w\" robots: \"0\" }\n";
  EXPECT_NE(error_of(unknown, 1).find("m.pbtxt:2: world names host 'x'"), std::string::npos) << error_of(unknown, 1);
  const std::string bad_address = "host { name: \"w\"\n address: \"10.0.0\" local: true }\nworld: \"w\"\n";
  EXPECT_NE(error_of(bad_address, 1).find("m.pbtxt:2: host 'w': address '10.0.0' is not an IPv4"), std::string::npos)
      << error_of(bad_address, 1);
  const std::string no_access = "host { name: \"w\" address: \"10.0.0.1\" }\nworld: \"w\"\n";
  EXPECT_NE(error_of(no_access, 1).find("neither ssh, command_prefix nor local"), std::string::npos);
  const std::string typo = "host { name: \"w\" adress: \"10.0.0.1\" }\n";
  EXPECT_NE(error_of(typo, 1).find("m.pbtxt:1:"), std::string::npos) << error_of(typo, 1);
  EXPECT_NE(error_of("host { name: \"w\" local: true }\nworld: \"w\"\nagents { host: \"w\" robots: \"3-1\" }\n", 4)
                .find("runs backwards"),
            std::string::npos);
  // A remote host with discovery LOOPBACK cannot work.
  const std::string loopback = std::string(kThreeHosts) + "discovery: LOOPBACK\n";
  EXPECT_NE(error_of(loopback, 5).find("discovery LOOPBACK keeps every process on this host"), std::string::npos);
}

TEST(HostManifest, SshConfigIsPassedWithMinusFRelativeToTheManifest) {
  const std::string dir = ::testing::TempDir() + "swarm_manifest_ssh";
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/robots.ssh_config") << "Host *\n  Port 2222\n";
  const std::string text =
      "host { name: \"w\" address: \"10.0.0.1\" local: true }\n"
      "host { name: \"a\" address: \"10.0.0.2\" ssh: \"robot@a.local\" ssh_config: \"robots.ssh_config\" }\n"
      "world: \"w\"\nagents { host: \"a\" robots: \"0\" }\n";
  const HostManifest m = parse_host_manifest(text, dir + "/m.pbtxt", 1);
  EXPECT_EQ(m.host("a").prefix, (std::vector<std::string>{"ssh", "-o", "BatchMode=yes", "-o", "ConnectTimeout=5", "-F",
                                                          dir + "/robots.ssh_config", "robot@a.local"}));
  // A missing file, and a config for a host that is not reached by ssh, are named.
  const std::string missing = error_of(
      "host { name: \"a\" ssh: \"robot@a\"\n ssh_config: \"nowhere/x\" }\nworld: \"a\"\n", 1);
  EXPECT_NE(missing.find("m.pbtxt:2: host 'a': ssh_config nowhere/x is not a file"), std::string::npos) << missing;
  const std::string local = error_of("host { name: \"a\" local: true ssh_config: \"x\" }\nworld: \"a\"\n", 1);
  EXPECT_NE(local.find("m.pbtxt:1: host 'a': ssh_config without ssh"), std::string::npos) << local;
  std::filesystem::remove_all(dir);
}

TEST(HostPlan, LanPeersAreEveryParticipantsDiscoveryPort) {
  const HostManifest m = parse_host_manifest(kThreeHosts, "m.pbtxt", 5);
  const HostPlan plan = HostPlan::from_manifest(m, "/usr/bin", std::nullopt, 5, false, 2);
  const HostAccess agent3 = plan.host_for(Role::agent(3));
  EXPECT_EQ(agent3.name, "b");
  EXPECT_EQ(agent3.bin_dir, "/opt/swarm/bin");
  const auto& args = agent3.extra_args;
  ASSERT_EQ(args.size(), 6u);
  EXPECT_EQ(args[1], "lan");
  EXPECT_EQ(args[3], "10.0.0.3");
  // Domain 2: 7400 + 500 + 10 + 2 id; the world (id 0) on w, agent i (id i+1) on its host.
  EXPECT_EQ(args[5], "10.0.0.1:7910,10.0.0.2:7912,10.0.0.2:7914,10.0.0.2:7916,10.0.0.3:7918,10.0.0.3:7920");
  EXPECT_EQ(plan.host_for(Role::world()).bin_dir, "/usr/bin");
  const auto checks = plan.host_checks();
  ASSERT_EQ(checks.size(), 3u);
  EXPECT_EQ(checks[0].host.name, "w");
  EXPECT_EQ(checks[0].binaries, std::vector<std::string>{"swarm_world"});
  EXPECT_EQ(checks[1].binaries, std::vector<std::string>{"swarm_agent"});
}

TEST(HostPlan, DiscoveryServerClientsGetEveryServer) {
  const HostManifest m = parse_host_manifest(kThreeHosts, "m.pbtxt", 5);
  const HostPlan plan = HostPlan::from_manifest(m, "/usr/bin", DiscoveryProfile::kDiscoveryServer, 5, false, 0);
  ASSERT_EQ(plan.discovery_servers().size(), 1u);
  EXPECT_EQ(plan.discovery_servers()[0].address, "10.0.0.1");
  const auto args = plan.host_for(Role::agent(0)).extra_args;
  EXPECT_EQ(args.back(), "10.0.0.1:11811");
  const auto cmd = plan.discovery_server_command(0, "<type>UDPv4</type>", true);
  ASSERT_EQ(cmd.size(), 3u);
  EXPECT_NE(cmd[2].find("rm -f server-*"), std::string::npos);
  EXPECT_NE(cmd[2].find("fast-discovery-server -i 0 -l 10.0.0.1 -p 11811 -b"), std::string::npos);
  EXPECT_NE(cmd[2].find("<interfaceWhiteList><address>10.0.0.1</address>"), std::string::npos);
  EXPECT_EQ(plan.discovery_server_command(0, "", false)[2].find("rm -f"), std::string::npos);
}

TEST(HostPlan, LanReachesAgentsPastParticipantId119) {
  std::string text =
      "host { name: \"w\" address: \"10.0.0.1\" command_prefix: \"sh -c\" }\nworld: \"w\"\n"
      "agents { host: \"w\" robots: \"0-129\" }\n";
  const HostManifest m = parse_host_manifest(text, "m.pbtxt", 130);
  const HostPlan lan = HostPlan::from_manifest(m, "/usr/bin", std::nullopt, 130, false, 0);
  // Agent 129 is participant 130: 7400 + 10 + 2 * 130, in domain 1's range of ports.
  const std::string peers = lan.host_for(Role::agent(0)).extra_args.back();
  EXPECT_NE(peers.find("10.0.0.1:7670"), std::string::npos) << peers;
  // No server named: the discovery server cannot be placed.
  EXPECT_THROW(HostPlan::from_manifest(m, "/usr/bin", DiscoveryProfile::kDiscoveryServer, 130, false, 0),
               std::invalid_argument);
  const HostManifest with_server = parse_host_manifest(text + "discovery_server: \"w\"\n", "m.pbtxt", 130);
  EXPECT_NO_THROW(HostPlan::from_manifest(with_server, "/usr/bin", DiscoveryProfile::kDiscoveryServer, 130, false, 0)
                      .host_for(Role::agent(129)));
}

TEST(ParticipantIds, BridgesComeAfterTheAgentsPast59Robots) {
  EXPECT_EQ(agent_participant_id(0), 1);
  EXPECT_EQ(agent_participant_id(199), 200);
  EXPECT_EQ(bridge_participant_id(0, 59), 60);  // the ids of the tests and examples
  EXPECT_EQ(bridge_participant_id(58, 59), 118);
  // 60 robots: agent 59 is participant 60, so the bridges start at 61.
  EXPECT_EQ(bridge_participant_id(0, 60), 61);
  EXPECT_EQ(highest_participant_id(60, true), 120);
  EXPECT_EQ(highest_participant_id(200, false), 200);
  EXPECT_EQ(participant_id_of(Role::bridge(3), 100), 104);
}

TEST(ParticipantIds, IdsPastTheUnicastRangeEndAtTheMissionsHighest) {
  // Up to 119 participants' ids (59 robots with bridges) there are none.
  EXPECT_LT(ids_past_unicast_range(mission_participants(59, true)).last,
            ids_past_unicast_range(mission_participants(59, true)).first);
  EXPECT_LT(ids_past_unicast_range(mission_participants(100)).last, 120);
  for (int robots = 1; robots <= 400; ++robots) {
    for (const bool bridges : {false, true}) {
      const ParticipantIdRange past = ids_past_unicast_range(mission_participants(robots, bridges));
      EXPECT_EQ(past.first, 120);
      const int highest = highest_participant_id(robots, bridges);
      // Every id past 119 that the mission uses is in the range, and none past it.
      if (highest > kMaxUnicastPeerId) EXPECT_EQ(past.last, highest) << robots << " robots, bridges " << bridges;
      else EXPECT_LT(past.last, past.first) << robots << " robots, bridges " << bridges;
    }
  }
}

TEST(ParticipantIds, PortsPastTheDomainsRangeAreNamed) {
  // Ids 0..119 keep to their domain; id 120 is the first of the next domain's ports.
  EXPECT_EQ(last_domain_of_ports(7, 119), 7);
  EXPECT_EQ(last_domain_of_ports(7, 120), 8);
  EXPECT_EQ(last_domain_of_ports(7, 200), 8);
  EXPECT_EQ(last_domain_of_ports(7, 245), 9);
  EXPECT_EQ(participant_ports_problem(0, 200), "");
  // Domain 232: 7400 + 58000 + 11 + 2 id passes 65535 from id 63 on.
  EXPECT_EQ(participant_ports_problem(232, 62), "");
  const std::string why = participant_ports_problem(232, 63);
  EXPECT_NE(why.find("participant id 63 on DDS domain 232 needs UDP port 65537"), std::string::npos) << why;
}

TEST(ParticipantIds, MissionPortsInTheEphemeralRangeAreWarnedOf) {
  // Domain 150, 201 participants: 44900 (multicast discovery) .. 44900 + 11 + 400.
  const PortRange ports = mission_ports(150, 200);
  EXPECT_EQ(ports.first, 44900);
  EXPECT_EQ(ports.last, 45311);
  EXPECT_TRUE(ports.overlaps(PortRange{32768, 60999}));
  EXPECT_FALSE(mission_ports(11, 200).overlaps(PortRange{32768, 60999}));
  EXPECT_TRUE(PortRange({10, 20}).overlaps(PortRange{20, 30}));
  EXPECT_FALSE(PortRange({10, 20}).overlaps(PortRange{21, 30}));
  // On this host: the warning follows its own range.
  const auto ephemeral = ephemeral_ports();
  ASSERT_TRUE(ephemeral) << "/proc/sys/net/ipv4/ip_local_port_range unreadable";
  for (int domain : {0, 11, 90, 101, 150, 200}) {
    const PortRange mission = mission_ports(domain, 200);
    const std::string warning = ephemeral_overlap_warning(domain, mission);
    EXPECT_EQ(warning.empty(), !mission.overlaps(*ephemeral)) << domain << ": " << warning;
    if (!warning.empty()) {
      EXPECT_NE(warning.find("DDS domain " + std::to_string(domain) + " listens on UDP ports " +
                             std::to_string(mission.first)),
                std::string::npos)
          << warning;
    }
  }
}

TEST(ProgressTicker, IsDueOncePerPeriodAfterTheStart) {
  using std::chrono::seconds;
  const auto t0 = ProgressTicker::Clock::time_point{} + seconds(1000);
  ProgressTicker ticker(seconds(60), t0);
  EXPECT_FALSE(ticker.due(t0 + seconds(59)));
  EXPECT_FALSE(ticker.due(t0 + seconds(60)));
  EXPECT_TRUE(ticker.due(t0 + seconds(61)));
  EXPECT_FALSE(ticker.due(t0 + seconds(62)));  // the next one is at 120 s
  EXPECT_TRUE(ticker.due(t0 + seconds(121)));
  EXPECT_DOUBLE_EQ(ticker.elapsed_s(t0 + seconds(121)), 121.0);
}

TEST(ProgressLineGate, ALineAtTheFirstStepAndAtEachScheduledStepElseOncePerPeriod) {
  using std::chrono::milliseconds;
  const auto t0 = ProgressLineGate::Clock::time_point{} + milliseconds(5000);
  ProgressLineGate gate({40, 10, 11}, milliseconds(100));
  EXPECT_TRUE(gate.due(0, t0));  // the first step
  EXPECT_FALSE(gate.due(1, t0 + milliseconds(1)));
  EXPECT_TRUE(gate.due(10, t0 + milliseconds(2)));  // scheduled, in any order
  EXPECT_TRUE(gate.due(11, t0 + milliseconds(3)));
  EXPECT_FALSE(gate.due(12, t0 + milliseconds(50)));
  EXPECT_TRUE(gate.due(13, t0 + milliseconds(103)));  // 0.1 s since the last line
  EXPECT_FALSE(gate.due(14, t0 + milliseconds(104)));
  EXPECT_TRUE(gate.due(45, t0 + milliseconds(105)));  // 40 was passed over (a resumed world)
  EXPECT_FALSE(gate.due(46, t0 + milliseconds(106)));
}

TEST(DiscoveryTiming, LeaseGrowsWithTheMissionPast40Participants) {
  EXPECT_EQ(mission_participants(30), 31);
  EXPECT_EQ(mission_participants(30, true), 61);
  const DiscoveryTiming small = discovery_timing_for(40);
  EXPECT_DOUBLE_EQ(small.lease_s, 3.0);
  EXPECT_DOUBLE_EQ(small.announcement_s, 1.0);
  const DiscoveryTiming hundred = discovery_timing_for(100);
  EXPECT_DOUBLE_EQ(hundred.lease_s, 30.0);
  EXPECT_DOUBLE_EQ(hundred.announcement_s, 5.0);
  const DiscoveryTiming fifty = discovery_timing_for(50);
  EXPECT_DOUBLE_EQ(fifty.lease_s, 15.0);
  EXPECT_DOUBLE_EQ(fifty.announcement_s, 5.0);
  EXPECT_DOUBLE_EQ(discovery_timing_for(120).lease_s, 36.0);
  const DiscoveryTiming past_range = discovery_timing_for(201);  // 200 agents and the world
  EXPECT_DOUBLE_EQ(past_range.lease_s, 603.0);
  EXPECT_DOUBLE_EQ(past_range.announcement_s, 5.0);
  // Never shorter than the profiles' own.
  for (int n = 1; n <= 1000; ++n) {
    EXPECT_GE(discovery_timing_for(n).lease_s, 3.0);
    EXPECT_GE(discovery_timing_for(n).lease_s + 1e-9, 3.0 * discovery_timing_for(n).announcement_s);
  }
}

TEST(HostPlan, CheckHostsNamesWhatIsMissing) {
  HostAccess ok;
  ok.name = "here";
  ok.prefix = {"sh", "-c"};
  ok.bin_dir = "/bin";
  HostAccess broken = ok;
  broken.name = "gone";
  broken.prefix = {"sh", "-c", "echo ssh: connect to host gone: No route to host; exit 255", "x"};
  EXPECT_EQ(check_hosts({HostCheck{ok, {"sh"}}}, {"/etc/hostname"}, 5.0), "");
  const std::string problems = check_hosts({HostCheck{ok, {"sh", "swarm_nothing"}}, HostCheck{broken, {"sh"}}},
                                           {"/nonexistent.pbtxt"}, 5.0);
  EXPECT_NE(problems.find("host here lacks /bin/swarm_nothing"), std::string::npos) << problems;
  EXPECT_NE(problems.find("host here lacks /nonexistent.pbtxt"), std::string::npos) << problems;
  EXPECT_NE(problems.find("host gone cannot be reached: ssh: connect to host gone: No route to host"),
            std::string::npos)
      << problems;
}

}  // namespace
}  // namespace swarm

namespace swarm {
namespace {

// The examples shipped in deploy/hosts stay valid (parsed only: nothing is reached).
TEST(HostManifest, ShippedExamplesParse) {
  const HostManifest netns = load_host_manifest(SWARM_SOURCE_DIR "/deploy/hosts/netns-4.pbtxt", 30);
  EXPECT_EQ(netns.robots_on("h3").size(), 10u);
  EXPECT_EQ(netns.discovery_servers.size(), 2u);
  const HostManifest lan = load_host_manifest(SWARM_SOURCE_DIR "/deploy/hosts/robots-lan.pbtxt", 3);
  EXPECT_EQ(lan.discovery, DiscoveryProfile::kLan);
  EXPECT_EQ(lan.host("robot-b").access, HostSpec::Access::kSsh);
}

}  // namespace
}  // namespace swarm
