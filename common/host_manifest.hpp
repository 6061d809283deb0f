#pragma once
/// Where each process of a mission runs, and how the launcher reaches each host (the
/// host manifest, deploy/hosts/*.pbtxt; idl/proto/host_manifest_loader reads it).
#include <map>
#include <string>
#include <vector>

namespace swarm {

/// How the processes of a mission find each other over DDS (deploy/qos/swarm_profiles.xml).
enum class DiscoveryProfile {
  /// Every process on this host: UDP on 127.0.0.1, unicast discovery over loopback.
  kLoopback,
  /// Several hosts: UDP unicast to initial peers made from the manifest, no multicast.
  kLan,
  /// fast-discovery-server(s); every participant a client of them.
  kDiscoveryServer,
};
/// "loopback", "lan", "discovery-server".
const char* to_string(DiscoveryProfile profile);
/// @throws std::invalid_argument naming the accepted names.
DiscoveryProfile discovery_profile_from(const std::string& name);

struct HostSpec {
  enum class Access { kLocal, kSsh, kCommandPrefix };
  std::string name;
  /// IPv4 address, "" if none was given.
  std::string address;
  Access access = Access::kLocal;
  /// user@host for kSsh.
  std::string ssh;
  /// The command that runs one shell line on the host (kSsh: the ssh command).
  std::vector<std::string> prefix;
  /// "" for the launcher's own folder.
  std::string bin_dir;
  /// What the binaries are run with there (e.g. {"qemu-aarch64"}); empty: run directly.
  std::vector<std::string> run_with;
  /// Line of its `host { }` block in the manifest.
  int line = 0;
};

struct HostManifest {
  /// The file it was read from.
  std::string source;
  std::vector<HostSpec> hosts;
  std::string world_host;
  /// Robot id -> host name.
  std::map<int, std::string> robot_host;
  std::vector<std::string> discovery_servers;
  /// Set when the manifest names one (discovery: ...); otherwise the launcher picks.
  bool discovery_given = false;
  DiscoveryProfile discovery = DiscoveryProfile::kLoopback;

  /// @throws std::out_of_range for a name that is not a host of the manifest.
  const HostSpec& host(const std::string& name) const;
  /// The robots of `host`, in order.
  std::vector<int> robots_on(const std::string& host) const;
};

/// Whether `text` is a dotted IPv4 address ("10.0.0.7").
bool is_ipv4_address(const std::string& text);

/// Parses "0-9,12" into robot ids. @throws std::invalid_argument saying what is wrong.
std::vector<int> parse_robot_ranges(const std::string& text);

}  // namespace swarm
