#pragma once
/// The DDS options every swarm-bc binary takes (--qos, --discovery, --address, --peers,
/// --discovery-servers; each also from the environment, so a systemd unit's
/// EnvironmentFile can set them), and their use before any participant exists.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "common/host_manifest.hpp"

namespace swarm::dds {

/// How this process's participants find the others (deploy/qos/swarm_profiles.xml has
/// one participant profile per discovery profile).
struct NetworkOptions {
  DiscoveryProfile discovery = DiscoveryProfile::kLoopback;
  /// This host's IPv4 address: the participants listen (and announce) only there
  /// (lan, discovery-server). Empty: every interface.
  std::string address;
  /// lan: where the others listen, "ADDR" (every participant id 0..119 there) or
  /// "ADDR:PORT" (one participant's metatraffic port).
  std::vector<std::string> peers;
  /// discovery-server: "ADDR:PORT" of server 0, then server 1.
  std::vector<std::string> servers;
  /// The world and agents of a lockstep mission know each other's endpoints from a plan
  /// (idl/dds/static_discovery.hpp) instead of learning them by SEDP: simple participant
  /// discovery (loopback, lan) only.
  bool static_endpoints = false;
};

/// The participant profile of `discovery` in deploy/qos/swarm_profiles.xml.
const char* participant_profile(DiscoveryProfile discovery);
/// "lan (address 10.0.0.2, 31 peers)": what the logs and the summary say.
std::string describe(const NetworkOptions& options);

/// Sets the options every participant of this process is made with.
/// @throws std::invalid_argument naming a bad address, peer or server, or a missing one.
void set_network(const NetworkOptions& options);
const NetworkOptions& network();

/// Command-line options and what they fill.
class DdsSetup {
 public:
  void add_to(CLI::App& app);
  /// Loads the XML profiles and sets the network; call before any participant exists.
  /// @throws std::runtime_error (a missing or invalid QoS file) or std::invalid_argument.
  void apply() const;
  const std::string& qos_file() const { return qos_file_; }

 private:
  std::string qos_file_;
  std::string discovery_ = "loopback";
  std::string address_;
  std::vector<std::string> peers_;
  std::vector<std::string> servers_;
  bool static_endpoints_ = false;
  std::string security_;
};

}  // namespace swarm::dds
