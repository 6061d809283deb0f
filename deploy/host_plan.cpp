#include "deploy/host_plan.hpp"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "common/participant_ids.hpp"

namespace swarm {
namespace {

/// Discovery servers listen on this port + 10 * domain + their index (two launches on
/// other domains never meet on one host).
constexpr int kDiscoveryServerBasePort = 11811;

std::string ranges_of(const std::vector<int>& ids) {
  std::string out;
  for (std::size_t i = 0; i < ids.size();) {
    std::size_t j = i;
    while (j + 1 < ids.size() && ids[j + 1] == ids[j] + 1) ++j;
    out += (out.empty() ? "" : ",") + std::to_string(ids[i]) + (j > i ? "-" + std::to_string(ids[j]) : "");
    i = j + 1;
  }
  return out;
}

}  // namespace

int participant_id_of(const Role& role, int robots) {
  switch (role.kind) {
    case Role::Kind::kWorld:
      return world_participant_id();
    case Role::Kind::kObserver:
      return observer_participant_id();
    case Role::Kind::kAgent:
      return agent_participant_id(role.index);
    case Role::Kind::kBridge:
      return bridge_participant_id(role.index, robots);
    case Role::Kind::kDiscoveryServer:
      return -1;
  }
  return -1;
}

HostPlan HostPlan::local(const std::string& bin_dir, DiscoveryProfile discovery, int domain) {
  HostPlan plan;
  plan.discovery_ = discovery;
  plan.domain_ = domain;
  HostAccess here;
  here.bin_dir = bin_dir;
  plan.hosts_.push_back(Placed{here, "127.0.0.1", {}});
  if (discovery == DiscoveryProfile::kLan)
    throw std::invalid_argument("--discovery lan needs --hosts (a host manifest)");
  if (discovery == DiscoveryProfile::kDiscoveryServer) {
    for (int i = 0; i < 2; ++i) {
      plan.servers_.push_back(DiscoveryServerSpec{
          i, "", "127.0.0.1", kDiscoveryServerBasePort + 10 * domain + i,
          (std::filesystem::temp_directory_path() / ("swarm-ds-" + std::to_string(domain) + "-" + std::to_string(i)))
              .string()});
    }
  }
  return plan;
}

HostPlan HostPlan::from_manifest(const HostManifest& manifest, const std::string& bin_dir,
                                 std::optional<DiscoveryProfile> discovery, int robots, bool bridges, int domain) {
  HostPlan plan;
  plan.discovery_ = discovery.value_or(manifest.discovery);
  plan.domain_ = domain;
  plan.robots_ = robots;
  plan.bridges_ = bridges;
  for (const auto& h : manifest.hosts) {
    HostAccess access;
    access.name = h.name;
    access.prefix = h.prefix;
    access.bin_dir = h.bin_dir.empty() ? bin_dir : h.bin_dir;
    access.run_with = h.run_with;
    plan.hosts_.push_back(Placed{access, h.address, {}});
    if (plan.discovery_ != DiscoveryProfile::kLoopback && h.address.empty()) {
      throw std::invalid_argument(manifest.source + ":" + std::to_string(h.line) + ": host '" + h.name +
                                  "' has no address, which discovery " + to_string(plan.discovery_) + " needs");
    }
  }
  auto index_of = [&manifest](const std::string& name) {
    for (std::size_t i = 0; i < manifest.hosts.size(); ++i) {
      if (manifest.hosts[i].name == name) return i;
    }
    throw std::out_of_range(manifest.source + ": no host named '" + name + "'");
  };
  plan.world_host_ = index_of(manifest.world_host);
  for (int r = 0; r < robots; ++r) plan.robot_host_.push_back(index_of(manifest.robot_host.at(r)));
  if (plan.discovery_ == DiscoveryProfile::kLan) {
    std::vector<Role> roles{bridges ? Role::observer() : Role::world()};
    for (int r = 0; r < robots; ++r) roles.push_back(Role::agent(r));
    for (int r = 0; bridges && r < robots; ++r) roles.push_back(Role::bridge(r));
    for (const auto& role : roles) {
      const int id = participant_id_of(role, robots);
      plan.peers_.push_back(plan.placed(role).address + ":" + std::to_string(discovery_unicast_port(domain, id)));
    }
  }
  if (plan.discovery_ == DiscoveryProfile::kDiscoveryServer) {
    if (manifest.discovery_servers.empty()) {
      throw std::invalid_argument(manifest.source + ": discovery DISCOVERY_SERVER needs 'discovery_server: HOST'");
    }
    for (std::size_t i = 0; i < manifest.discovery_servers.size(); ++i) {
      const auto& host = manifest.host(manifest.discovery_servers[i]);
      plan.servers_.push_back(DiscoveryServerSpec{static_cast<int>(i), host.name, host.address,
                                                  kDiscoveryServerBasePort + 10 * domain + static_cast<int>(i),
                                                  "/tmp/swarm-ds-" + std::to_string(domain) + "-" + std::to_string(i)});
    }
  }
  return plan;
}

const HostPlan::Placed& HostPlan::placed(const Role& role) const {
  switch (role.kind) {
    case Role::Kind::kWorld:
    case Role::Kind::kObserver:
      return hosts_[world_host_];
    case Role::Kind::kAgent:
    case Role::Kind::kBridge:
      return robot_host_.empty() ? hosts_.front() : hosts_[robot_host_.at(static_cast<std::size_t>(role.index))];
    case Role::Kind::kDiscoveryServer: {
      const auto& server = servers_.at(static_cast<std::size_t>(role.index));
      for (const auto& h : hosts_) {
        if (h.access.name == server.host) return h;
      }
      return hosts_.front();
    }
  }
  return hosts_.front();
}

HostAccess HostPlan::host_for(const Role& role) const {
  const Placed& p = placed(role);
  HostAccess access = p.access;
  if (role.kind == Role::Kind::kDiscoveryServer) {
    access.run_with.clear();  // the host's own fast-discovery-server
    return access;
  }
  access.extra_args = {"--discovery", to_string(discovery_)};
  access.extra_args.insert(access.extra_args.end(), p.more_args.begin(), p.more_args.end());
  if (discovery_ == DiscoveryProfile::kLoopback) return access;
  access.extra_args.insert(access.extra_args.end(), {"--address", p.address});
  if (discovery_ == DiscoveryProfile::kLan) {
    std::string peers;
    for (const auto& peer : peers_) peers += (peers.empty() ? "" : ",") + peer;
    access.extra_args.insert(access.extra_args.end(), {"--peers", peers});
  } else {
    std::string servers;
    for (const auto& s : servers_) servers += (servers.empty() ? "" : ",") + s.address + ":" + std::to_string(s.port);
    access.extra_args.insert(access.extra_args.end(), {"--discovery-servers", servers});
  }
  return access;
}

std::vector<std::pair<HostAccess, std::vector<Role>>> HostPlan::roles_by_host(bool agents) const {
  std::vector<std::pair<HostAccess, std::vector<Role>>> out;
  auto add = [&](const Role& role) {
    const Placed& p = placed(role);
    for (auto& [access, roles] : out) {
      if (access.name == p.access.name) {
        roles.push_back(role);
        return;
      }
    }
    out.push_back({p.access, {role}});
  };
  add(Role{bridges_ ? Role::Kind::kObserver : Role::Kind::kWorld, 0});
  for (int i = 0; i < robots_; ++i) {
    if (agents) add(Role{Role::Kind::kAgent, i});
    if (bridges_) add(Role{Role::Kind::kBridge, i});
  }
  return out;
}

void HostPlan::add_host_args(const std::string& name, const std::vector<std::string>& args) {
  for (auto& h : hosts_) {
    if (h.access.name != name) continue;
    h.more_args.insert(h.more_args.end(), args.begin(), args.end());
    return;
  }
  throw std::invalid_argument("no host '" + name + "' in the plan");
}

std::vector<std::string> HostPlan::discovery_server_command(int index, const std::string& profile_xml,
                                                            bool fresh) const {
  const DiscoveryServerSpec& s = servers_.at(static_cast<std::size_t>(index));
  // Its profile with the UDP transport held to its address, written into its folder;
  // -b keeps its backup there, from which a restart after a kill -9 resumes.
  std::string xml = profile_xml;
  const std::string marker = "<type>UDPv4</type>";
  if (const auto at = xml.find(marker); at != std::string::npos) {
    xml.insert(at + marker.size(), "<interfaceWhiteList><address>" + s.address + "</address></interfaceWhiteList>");
  }
  const std::string line = "mkdir -p " + shell_quote(s.dir) + " && cd " + shell_quote(s.dir) +
                           (fresh ? " && rm -f server-*" : "") + " && printf %s " + shell_quote(xml) +
                           " > profile.xml && exec fast-discovery-server -i " + std::to_string(s.index) + " -l " +
                           s.address + " -p " + std::to_string(s.port) + " -b -x profile.xml";
  return {"/bin/sh", "-c", line};
}

std::vector<HostCheck> HostPlan::host_checks() const {
  std::vector<HostCheck> checks;
  auto need = [&](std::size_t host, const std::string& binary) {
    for (auto& c : checks) {
      if (c.host.name == hosts_[host].access.name) {
        if (std::find(c.binaries.begin(), c.binaries.end(), binary) == c.binaries.end()) c.binaries.push_back(binary);
        return;
      }
    }
    checks.push_back(HostCheck{hosts_[host].access, {binary}});
  };
  need(world_host_, bridges_ ? "swarm_observe" : "swarm_world");
  for (std::size_t host : robot_host_) {
    need(host, "swarm_agent");
    if (bridges_) need(host, "swarm_bridge_sim");
  }
  for (const auto& s : servers_) {
    for (std::size_t i = 0; i < hosts_.size(); ++i) {
      if (hosts_[i].access.name == s.host) need(i, "/usr/bin/fast-discovery-server");
    }
  }
  return checks;
}

std::string HostPlan::describe() const {
  std::string text = std::string("discovery ") + to_string(discovery_);
  if (robot_host_.empty()) return text + ", every process on this host";
  text += "; " + std::string(bridges_ ? "swarm_observe" : "swarm_world") + " on " + hosts_[world_host_].access.name;
  for (std::size_t h = 0; h < hosts_.size(); ++h) {
    std::vector<int> ids;
    for (std::size_t r = 0; r < robot_host_.size(); ++r) {
      if (robot_host_[r] == h) ids.push_back(static_cast<int>(r));
    }
    if (!ids.empty()) text += "; robots " + ranges_of(ids) + " on " + hosts_[h].access.name;
  }
  for (const auto& s : servers_) {
    text += "; discovery server " + std::to_string(s.index) + " on " + (s.host.empty() ? "this host" : s.host) + " (" +
            s.address + ":" + std::to_string(s.port) + ")";
  }
  return text;
}

std::string check_hosts(const std::vector<HostCheck>& checks, const std::vector<std::string>& files, double timeout_s) {
  std::string problems;
  for (const auto& [h, binaries] : checks) {
    std::string line = "echo reached";
    for (const auto& b : binaries) {
      const std::string path = b.find('/') == std::string::npos ? (std::filesystem::path(h.bin_dir) / b).string() : b;
      line += "; test -x " + shell_quote(path) + " || echo missing: " + shell_quote(path);
    }
    for (const auto& f : files) line += "; test -r " + shell_quote(f) + " || echo missing: " + shell_quote(f);
    const HostCommandResult r = run_on_host(h, line, timeout_s);
    const std::string name = h.name.empty() ? "this host" : "host " + h.name;
    if (!r.finished) {
      problems += name + ": no answer within " + std::to_string(static_cast<int>(timeout_s)) + " s through '" +
                  (h.prefix.empty() ? std::string("sh") : h.prefix.front()) + "'\n";
      continue;
    }
    if (r.output.rfind("reached", 0) != 0) {
      problems += name + " cannot be reached: " + (r.output.empty() ? describe_status(r.status) : r.output) + "\n";
      continue;
    }
    std::size_t at = 0;
    while ((at = r.output.find("missing: ", at)) != std::string::npos) {
      const auto end = r.output.find('\n', at);
      problems += name + " lacks " +
                  r.output.substr(at + 9, end == std::string::npos ? std::string::npos : end - at - 9) + "\n";
      at = end == std::string::npos ? r.output.size() : end;
    }
  }
  return problems;
}

bool use_static_discovery(const std::string& choice, const StaticDiscoveryCase& mission) {
  if (choice != "auto" && choice != "on" && choice != "off") {
    throw std::invalid_argument("--static-discovery '" + choice + "': give on, off or auto");
  }
  if (choice == "off") return false;
  const bool covered =
      !mission.wall_clock && !mission.await_agents && mission.discovery != DiscoveryProfile::kDiscoveryServer;
  if (choice == "on") {
    if (!covered) {
      throw std::invalid_argument("--static-discovery on: the plan holds a lockstep mission's world and agents with "
                                  "simple discovery, not the wall clock, --await-agents or the discovery server");
    }
    return true;
  }
  return covered && !mission.manifest && mission.discovery == DiscoveryProfile::kLoopback &&
         highest_participant_id(mission.robots, false) > kMaxUnicastPeerId;
}

}  // namespace swarm
