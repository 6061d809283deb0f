#include "idl/dds/dds_setup.hpp"

#include <spdlog/spdlog.h>

#include <stdexcept>

#include "idl/dds/dds_node.hpp"
#include "idl/dds/security.hpp"

namespace swarm::dds {
namespace {

NetworkOptions& current() {
  static NetworkOptions options;
  return options;
}


/// "ADDR" or "ADDR:PORT" (port 1..65535; with `port_required` the port must be there).
void check_locator(const std::string& what, const std::string& text, bool port_required) {
  const auto colon = text.find(':');
  const std::string addr = text.substr(0, colon);
  if (!is_ipv4_address(addr)) throw std::invalid_argument(what + " '" + text + "': '" + addr + "' is not an IPv4 address");
  if (colon == std::string::npos) {
    if (port_required) throw std::invalid_argument(what + " '" + text + "': give ADDR:PORT");
    return;
  }
  std::size_t used = 0;
  long port = -1;
  try {
    port = std::stol(text.substr(colon + 1), &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() - colon - 1 || port < 1 || port > 65535) {
    throw std::invalid_argument(what + " '" + text + "': the port must be 1..65535");
  }
}

}  // namespace

const char* participant_profile(DiscoveryProfile discovery) {
  switch (discovery) {
    case DiscoveryProfile::kLoopback:
      return "swarm_participant";
    case DiscoveryProfile::kLan:
      return "swarm_participant_lan";
    case DiscoveryProfile::kDiscoveryServer:
      return "swarm_participant_ds_client";
  }
  return "swarm_participant";
}

std::string describe(const NetworkOptions& o) {
  std::string text = to_string(o.discovery);
  if (o.discovery == DiscoveryProfile::kLoopback) return text + (o.static_endpoints ? ", static endpoint discovery" : "");
  text += " (address " + (o.address.empty() ? std::string("any") : o.address);
  if (o.discovery == DiscoveryProfile::kLan) text += ", " + std::to_string(o.peers.size()) + " peers";
  if (o.discovery == DiscoveryProfile::kDiscoveryServer) {
    text += ", servers";
    for (const auto& s : o.servers) text += " " + s;
  }
  return text + ")" + (o.static_endpoints ? ", static endpoint discovery" : "");
}

void set_network(const NetworkOptions& options) {
  if (!options.address.empty() && !is_ipv4_address(options.address)) {
    throw std::invalid_argument("--address '" + options.address + "' is not an IPv4 address");
  }
  for (const auto& p : options.peers) check_locator("--peers", p, false);
  for (const auto& s : options.servers) check_locator("--discovery-servers", s, true);
  if (options.discovery == DiscoveryProfile::kLan && options.peers.empty()) {
    throw std::invalid_argument("--discovery lan needs --peers (SWARM_PEERS): the addresses of the other hosts");
  }
  if (options.discovery == DiscoveryProfile::kDiscoveryServer && options.servers.empty()) {
    throw std::invalid_argument(
        "--discovery discovery-server needs --discovery-servers (SWARM_DISCOVERY_SERVERS): ADDR:PORT of each server");
  }
  if (options.discovery == DiscoveryProfile::kDiscoveryServer && options.static_endpoints) {
    throw std::invalid_argument("--static-discovery needs simple participant discovery (loopback or lan), not the "
                                "discovery server");
  }
  if (options.discovery != DiscoveryProfile::kDiscoveryServer && !options.servers.empty()) {
    throw std::invalid_argument("--discovery-servers is for --discovery discovery-server");
  }
  current() = options;
}

const NetworkOptions& network() { return current(); }

void DdsSetup::add_to(CLI::App& app) {
  app.add_option("--qos", qos_file_,
                 "Fast DDS XML profiles (default: $SWARM_QOS_FILE or deploy/qos/swarm_profiles.xml)");
  app.add_option("--discovery", discovery_,
                 "how participants find each other: loopback (this host only), lan (UDP unicast to --peers, no "
                 "multicast) or discovery-server (clients of --discovery-servers)")
      ->envname("SWARM_DISCOVERY")
      ->check(CLI::IsMember({"loopback", "lan", "discovery-server"}));
  app.add_option("--address", address_, "this host's IPv4 address (lan, discovery-server): listen only there")
      ->envname("SWARM_ADDRESS");
  app.add_option("--peers", peers_, "lan: ADDR or ADDR:PORT of the other participants (comma-separated)")
      ->envname("SWARM_PEERS")
      ->delimiter(',');
  app.add_option("--discovery-servers", servers_, "discovery-server: ADDR:PORT of server 0, then 1 (comma-separated)")
      ->envname("SWARM_DISCOVERY_SERVERS")
      ->delimiter(',');
  app.add_flag("--static-discovery", static_endpoints_,
               "lockstep world and agents: take each other's endpoints from the mission's plan instead of endpoint "
               "discovery (for missions past ~120 processes on one host)")
      ->envname("SWARM_STATIC_DISCOVERY");
  app.add_option("--security", security_,
                 "DDS-Security: the mission's keystore (scripts/keystore), or this participant's enclave folder; "
                 "only authenticated participants join, each writing only what its permissions allow "
                 "(docs/security.md)")
      ->envname("SWARM_SECURITY");
}

void DdsSetup::apply() const {
  const std::string path = profiles_path(qos_file_);
  load_profiles(path);
  spdlog::info("DDS profiles: {}", path);
  NetworkOptions options;
  options.discovery = discovery_profile_from(discovery_);
  options.address = address_;
  options.peers = peers_;
  options.servers = servers_;
  options.static_endpoints = static_endpoints_;
  if (!security_.empty()) check_security_fits(options.static_endpoints, options.discovery);
  set_network(options);
  set_security_keystore(security_);
  spdlog::info("DDS discovery: {}", describe(options));
  if (!security_.empty()) spdlog::info("DDS-Security: keystore {}", security_);
}

}  // namespace swarm::dds
