#pragma once
/// Where the processes of one mission run, and how they find each other: made from a
/// host manifest (swarm_launch --hosts) or for this host alone, then checked on every
/// host before anything starts.
#include <optional>
#include <string>
#include <vector>

#include "common/host_manifest.hpp"
#include "deploy/process.hpp"

namespace swarm {

/// The RTPS participant ids that name the mission's processes (common/participant_ids.hpp:
/// the world or observer 0, agent i i+1, the bridges after them); -1 for a discovery server.
int participant_id_of(const Role& role, int robots);

/// One fast-discovery-server of the mission.
struct DiscoveryServerSpec {
  int index = 0;
  std::string host;
  std::string address;
  int port = 0;
  /// Its folder on that host (its -b backup file lives there).
  std::string dir;
};

/// A host and the binaries (names in its bin_dir, or absolute paths) it must have.
struct HostCheck {
  HostAccess host;
  std::vector<std::string> binaries;
};

class HostPlan {
 public:
  /// All on this host: loopback, or (discovery-server) servers on 127.0.0.1.
  /// @param bin_dir the launcher's folder
  static HostPlan local(const std::string& bin_dir, DiscoveryProfile discovery, int domain);
  /// From a manifest; `discovery` overrides the manifest's when set.
  /// @throws std::invalid_argument (with the manifest's name) when the profile cannot
  /// serve it (lan beyond participant id 119).
  static HostPlan from_manifest(const HostManifest& manifest, const std::string& bin_dir,
                                std::optional<DiscoveryProfile> discovery, int robots, bool bridges, int domain);

  DiscoveryProfile discovery() const { return discovery_; }
  const std::vector<DiscoveryServerSpec>& discovery_servers() const { return servers_; }
  /// How `role` is started: its host, binaries and the DDS arguments it gets.
  HostAccess host_for(const Role& role) const;
  /// The command of discovery server `index` (a shell line through /bin/sh, so that it
  /// runs in its folder and writes its profile there first). `fresh`: the backup of an
  /// earlier mission is removed first; otherwise the server resumes from its backup.
  std::vector<std::string> discovery_server_command(int index, const std::string& profile_xml, bool fresh) const;
  /// The hosts any process runs on, each once, with the binaries it runs there.
  std::vector<HostCheck> host_checks() const;
  /// The roles each host runs: the world (or with bridges the observer), the agents (with
  /// `agents`: the launcher starts them) and the bridges. Hosts that run none are left out.
  std::vector<std::pair<HostAccess, std::vector<Role>>> roles_by_host(bool agents) const;
  /// Arguments every swarm-bc process on host `name` gets after its DDS ones (e.g.
  /// --security with that host's own copy of the enclaves).
  /// @throws std::invalid_argument if no host has that name.
  void add_host_args(const std::string& name, const std::vector<std::string>& args);
  /// "lan: world on w, agents 0-9 on a, ..." for the log.
  std::string describe() const;

 private:
  struct Placed {
    HostAccess access;
    std::string address;
    /// add_host_args's.
    std::vector<std::string> more_args;
  };
  const Placed& placed(const Role& role) const;

  DiscoveryProfile discovery_ = DiscoveryProfile::kLoopback;
  int domain_ = 0;
  int robots_ = 0;
  bool bridges_ = false;
  std::vector<Placed> hosts_;
  std::size_t world_host_ = 0;
  std::vector<std::size_t> robot_host_;
  std::vector<DiscoveryServerSpec> servers_;
  /// lan: ADDR:PORT of every participant of the mission.
  std::vector<std::string> peers_;
};

/// What a mission is, for the choice of static endpoint discovery.
struct StaticDiscoveryCase {
  int robots = 0;
  bool wall_clock = false;
  /// The agents are started by others and take the mission by DDS (--await-agents).
  bool await_agents = false;
  DiscoveryProfile discovery = DiscoveryProfile::kLoopback;
  /// The processes are placed by a host manifest (--hosts).
  bool manifest = false;
};

/// Whether the world and agents use static endpoint discovery (idl/dds/static_discovery.hpp;
/// swarm_launch --static-discovery). `choice` "on", "off", or "auto": on for a lockstep
/// mission of world and agents on this host alone (loopback) whose participant ids pass
/// the unicast range (past kMaxUnicastPeerId), where endpoint discovery was measured to
/// collapse on 2 cores (docs/hosts.md, "Scale on one host").
/// @throws std::invalid_argument for "on" where the plan does not cover the mission (the
///         wall clock, --await-agents, the discovery server), or an unknown choice.
bool use_static_discovery(const std::string& choice, const StaticDiscoveryCase& mission);

/// Checks that every host answers through its prefix and holds its binaries and `files`
/// (paths every host must read, e.g. the scenario), each within `timeout_s`.
/// @returns "" if all is there, else one line per problem, naming the host.
std::string check_hosts(const std::vector<HostCheck>& checks, const std::vector<std::string>& files, double timeout_s);

}  // namespace swarm
