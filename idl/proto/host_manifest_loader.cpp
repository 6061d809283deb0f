#include "idl/proto/host_manifest_loader.hpp"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "hosts.pb.h"
#include "idl/proto/text_format_errors.hpp"

namespace swarm {
namespace {

namespace pb = google::protobuf;


std::vector<std::string> split_words(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}


/// Errors that name the line of a field of the manifest.
class Checker {
 public:
  Checker(const std::string& source, const hosts::Manifest& msg, const pb::TextFormat::ParseInfoTree& tree)
      : source_(source), msg_(msg), tree_(tree) {}

  /// Line (1-based) of top-level field `field` [index], or of a field inside it.
  int line_of(const std::string& field, int index = -1, const std::string& inner = "") const {
    const pb::FieldDescriptor* f = msg_.GetDescriptor()->FindFieldByName(field);
    if (f == nullptr) return 0;
    const auto at = tree_.GetLocation(f, index);
    int line = at.line;
    if (!inner.empty() && f->type() == pb::FieldDescriptor::TYPE_MESSAGE && index >= 0) {
      const pb::TextFormat::ParseInfoTree* nested = tree_.GetTreeForNested(f, index);
      const pb::FieldDescriptor* g = f->message_type()->FindFieldByName(inner);
      if (nested != nullptr && g != nullptr && nested->GetLocation(g, -1).line >= 0)
        line = nested->GetLocation(g, -1).line;
    }
    return line + 1;
  }
  [[noreturn]] void fail(int line, const std::string& what) const {
    throw ScenarioError(source_ + ":" + (line > 0 ? std::to_string(line) : std::string("?")) + ": " + what);
  }

 private:
  const std::string& source_;
  const hosts::Manifest& msg_;
  const pb::TextFormat::ParseInfoTree& tree_;
};

}  // namespace

HostManifest parse_host_manifest(const std::string& text, const std::string& source, int robots) {
  hosts::Manifest msg;
  pb::TextFormat::Parser parser;
  FirstParseError errors(source);
  pb::TextFormat::ParseInfoTree tree;
  parser.RecordErrorsTo(&errors);
  parser.WriteLocationsTo(&tree);
  if (!parser.ParseFromString(text, &msg)) {
    throw ScenarioError(errors.first().empty() ? source + ": cannot parse the host manifest" : errors.first());
  }
  const Checker check(source, msg, tree);
  HostManifest m;
  m.source = source;
  std::set<std::string> names;
  std::set<std::string> addresses;
  for (int i = 0; i < msg.host_size(); ++i) {
    const hosts::Host& h = msg.host(i);
    HostSpec spec;
    spec.line = check.line_of("host", i);
    spec.name = h.name();
    if (spec.name.empty()) check.fail(spec.line, "host " + std::to_string(i) + " has no name");
    if (!names.insert(spec.name).second)
      check.fail(check.line_of("host", i, "name"), "a second host named '" + spec.name + "'");
    if (h.has_address()) {
      if (!is_ipv4_address(h.address())) {
        check.fail(check.line_of("host", i, "address"),
                   "host '" + spec.name + "': address '" + h.address() + "' is not an IPv4 address (like 10.0.0.7)");
      }
      if (!addresses.insert(h.address()).second) {
        check.fail(check.line_of("host", i, "address"),
                   "host '" + spec.name + "': address " + h.address() + " is another host's too");
      }
      spec.address = h.address();
    }
    switch (h.access_case()) {
      case hosts::Host::kSsh:
        if (h.ssh().empty() || h.ssh().find(' ') != std::string::npos) {
          check.fail(check.line_of("host", i, "ssh"),
                     "host '" + spec.name + "': ssh wants user@host, got '" + h.ssh() + "'");
        }
        spec.access = HostSpec::Access::kSsh;
        spec.ssh = h.ssh();
        spec.prefix = {"ssh", "-o", "BatchMode=yes", "-o", "ConnectTimeout=5"};
        if (h.has_ssh_config()) {
          std::filesystem::path config(h.ssh_config());
          if (config.is_relative()) config = std::filesystem::path(source).parent_path() / config;
          if (!std::filesystem::is_regular_file(config)) {
            check.fail(check.line_of("host", i, "ssh_config"),
                       "host '" + spec.name + "': ssh_config " + config.string() + " is not a file");
          }
          spec.prefix.insert(spec.prefix.end(), {"-F", config.string()});
        }
        spec.prefix.push_back(h.ssh());
        break;
      case hosts::Host::kCommandPrefix:
        spec.access = HostSpec::Access::kCommandPrefix;
        spec.prefix = split_words(h.command_prefix());
        if (spec.prefix.empty())
          check.fail(check.line_of("host", i, "command_prefix"), "host '" + spec.name + "': empty command_prefix");
        break;
      case hosts::Host::kLocal:
        spec.access = HostSpec::Access::kLocal;
        break;
      case hosts::Host::ACCESS_NOT_SET:
        check.fail(spec.line,
                   "host '" + spec.name + "' says neither ssh, command_prefix nor local: how is it reached?");
    }
    if (h.has_ssh_config() && h.access_case() != hosts::Host::kSsh) {
      check.fail(check.line_of("host", i, "ssh_config"), "host '" + spec.name + "': ssh_config without ssh");
    }
    spec.bin_dir = h.bin_dir();
    spec.run_with = split_words(h.run_with());
    m.hosts.push_back(std::move(spec));
  }
  if (m.hosts.empty()) check.fail(1, "no host { } in the manifest");
  auto known = [&](const std::string& name, int line, const std::string& what) {
    if (names.count(name) == 0) check.fail(line, what + " names host '" + name + "', which the manifest does not list");
  };
  if (!msg.has_world()) check.fail(1, "no 'world: HOST' (where swarm_world or swarm_observe runs)");
  known(msg.world(), check.line_of("world"), "world");
  m.world_host = msg.world();
  for (int i = 0; i < msg.agents_size(); ++i) {
    const auto& p = msg.agents(i);
    known(p.host(), check.line_of("agents", i, "host"), "agents");
    std::vector<int> ids;
    try {
      ids = parse_robot_ranges(p.robots());
    } catch (const std::invalid_argument& e) {
      check.fail(check.line_of("agents", i, "robots"), e.what());
    }
    for (int r : ids) {
      if (r >= robots) {
        check.fail(check.line_of("agents", i, "robots"),
                   "robot " + std::to_string(r) + " is out of range: the mission has " + std::to_string(robots) +
                       " robots (ids 0.." + std::to_string(robots - 1) + ")");
      }
      if (!m.robot_host.emplace(r, p.host()).second) {
        check.fail(check.line_of("agents", i, "robots"),
                   "robot " + std::to_string(r) + " is placed twice (on " + m.robot_host[r] + " and " + p.host() + ")");
      }
    }
  }
  for (int r = 0; r < robots; ++r) {
    if (m.robot_host.count(r) == 0) {
      check.fail(check.line_of("agents", msg.agents_size() - 1),
                 "robot " + std::to_string(r) + " has no host: every robot needs one 'agents { host: .. robots: .. }'");
    }
  }
  if (msg.discovery_server_size() > 2) check.fail(check.line_of("discovery_server", 2), "at most 2 discovery servers");
  for (int i = 0; i < msg.discovery_server_size(); ++i) {
    known(msg.discovery_server(i), check.line_of("discovery_server", i), "discovery_server");
    m.discovery_servers.push_back(msg.discovery_server(i));
  }
  m.discovery_given = msg.discovery() != hosts::Manifest::DEFAULT;
  switch (msg.discovery()) {
    case hosts::Manifest::LOOPBACK:
      m.discovery = DiscoveryProfile::kLoopback;
      break;
    case hosts::Manifest::LAN:
      m.discovery = DiscoveryProfile::kLan;
      break;
    case hosts::Manifest::DISCOVERY_SERVER:
      m.discovery = DiscoveryProfile::kDiscoveryServer;
      break;
    case hosts::Manifest::DEFAULT: {
      bool all_addressed = true;
      for (const auto& h : m.hosts) all_addressed = all_addressed && !h.address.empty();
      m.discovery = all_addressed ? DiscoveryProfile::kLan : DiscoveryProfile::kLoopback;
      break;
    }
  }
  if (m.discovery != DiscoveryProfile::kLoopback) {
    for (const auto& h : m.hosts) {
      if (h.address.empty()) {
        check.fail(h.line,
                   "host '" + h.name + "' has no address, which discovery " + to_string(m.discovery) + " needs");
      }
    }
  }
  if (m.discovery == DiscoveryProfile::kDiscoveryServer && m.discovery_servers.empty()) {
    check.fail(check.line_of("discovery"), "discovery DISCOVERY_SERVER needs 'discovery_server: HOST' (one or two)");
  }
  if (m.discovery == DiscoveryProfile::kLoopback) {
    for (const auto& h : m.hosts) {
      if (h.access != HostSpec::Access::kLocal) {
        check.fail(h.line,
                   "host '" + h.name + "' is not this host, but discovery LOOPBACK keeps every process on this host");
      }
    }
  }
  return m;
}

HostManifest load_host_manifest(const std::string& path, int robots) {
  std::ifstream in(path);
  if (!in) throw ScenarioError(path + ": cannot read the host manifest");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_host_manifest(text.str(), path, robots);
}

}  // namespace swarm
