#include "deploy/mission_security.hpp"

#include <openssl/evp.h>
#include <unistd.h>

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/participant_ids.hpp"
#include "deploy/host_plan.hpp"
#include "deploy/process.hpp"
#include "idl/dds/security.hpp"

namespace swarm {
namespace {

namespace fs = std::filesystem;

/// Making a keystore of a few hundred enclaves takes openssl a few seconds each hundred.
constexpr double kKeystoreToolTimeoutS = 600.0;

/// A host's answer to a short shell line, within this.
constexpr double kHostCopyTimeoutS = 30.0;
/// The files of an enclave folder (idl/dds/security.hpp's find_enclave reads them).
constexpr const char* kEnclaveFiles[] = {"cert.pem",       "key.pem",       "identity_ca.cert.pem",
                                         "permissions_ca.cert.pem", "governance.p7s", "permissions.p7s"};

std::string base64(const std::string& bytes) {
  std::string out(4 * ((bytes.size() + 2) / 3) + 1, '\0');  // EVP_EncodeBlock adds a NUL
  const int n = EVP_EncodeBlock(reinterpret_cast<unsigned char*>(out.data()),
                                reinterpret_cast<const unsigned char*>(bytes.data()), static_cast<int>(bytes.size()));
  out.resize(static_cast<std::size_t>(n));
  return out;
}

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) throw std::runtime_error("--security: cannot read " + path);
  return text.str();
}

}  // namespace

std::string enclave_of(const Role& role) {
  switch (role.kind) {
    case Role::Kind::kWorld:
      return kWorldParticipantName;
    case Role::Kind::kObserver:
      return kObserverParticipantName;
    case Role::Kind::kAgent:
      return agent_participant_name(role.index);
    case Role::Kind::kBridge:
      return bridge_participant_name(role.index);
    case Role::Kind::kDiscoveryServer:
      break;
  }
  throw std::invalid_argument("a discovery server has no enclave: Fast DDS 2.9.1 has no secure discovery server");
}

HostEnclaves::HostEnclaves(const std::string& keystore, HostPlan& plan, bool await_agents) {
  for (const auto& [host, roles] : plan.roles_by_host(!await_agents)) {
    std::vector<std::string> names;
    for (const auto& role : roles) names.push_back(enclave_of(role));
    const bool world_host = std::any_of(roles.begin(), roles.end(), [](const Role& r) {
      return r.kind == Role::Kind::kWorld || r.kind == Role::Kind::kObserver;
    });
    if (await_agents && world_host) names.push_back(kLauncherParticipantName);  // the world publishes the mission
    const std::string dir = "/tmp/swarm_enclaves_" + std::to_string(::getpid()) + "_" + (host.name.empty() ? "local" : host.name);
    copies_.emplace_back(host, dir);
    for (const auto& name : names) {
      const dds::Enclave e = dds::find_enclave(keystore, name);
      const std::string folder = dir + "/enclaves/" + name;
      std::string line = "umask 077 && mkdir -p " + shell_quote(folder);
      for (const char* file : kEnclaveFiles) {
        line += " && printf %s " + shell_quote(base64(file_text(e.folder + "/" + file))) + " | base64 -d > " +
                shell_quote(folder + "/" + file);
      }
      const HostCommandResult r = run_on_host(host, line, kHostCopyTimeoutS);
      if (!r.ok()) {
        throw std::runtime_error("--security: host " + host.name + " could not take the enclave " + name + " (" +
                                 (r.finished ? describe_status(r.status) : std::string("no answer in time")) +
                                 "): " + r.output);
      }
    }
    plan.add_host_args(host.name, {"--security", dir});
    given_.emplace_back(host.name, names);
  }
}

HostEnclaves::~HostEnclaves() {
  for (const auto& [host, dir] : copies_) run_on_host(host, "rm -rf " + shell_quote(dir), kHostCopyTimeoutS);
}

std::vector<std::string> launched_enclaves(int robots, bool bridges, bool start_agents) {
  std::vector<std::string> names{bridges ? kObserverParticipantName : kWorldParticipantName};
  // Agents that await their mission take it from the world's publisher, which is the
  // launcher's participant.
  if (!start_agents) names.push_back(kLauncherParticipantName);
  for (int i = 0; start_agents && i < robots; ++i) names.push_back(agent_participant_name(i));
  for (int i = 0; bridges && i < robots; ++i) names.push_back(bridge_participant_name(i));
  return names;
}

MissionKeystore::MissionKeystore(const MissionSecurityRequest& request) {
  if (request.choice == "auto") {
    char pattern[] = "/tmp/swarm_keystore_XXXXXX";
    if (mkdtemp(pattern) == nullptr) throw std::runtime_error("--security auto: cannot make a folder in /tmp");
    made_in_ = pattern;
    dir_ = made_in_ + "/keystore";
    const std::string line = shell_quote(request.keystore_tool) + " create " + shell_quote(dir_) + " --robots " +
                             std::to_string(request.robots) + " --domains " + std::to_string(request.domain);
    const HostCommandResult r = run_on_host(HostAccess{}, line, kKeystoreToolTimeoutS);
    if (!r.ok()) {
      throw std::runtime_error("--security auto: " + request.keystore_tool + " failed (" +
                               (r.finished ? describe_status(r.status) : std::string("no end in time")) +
                               "): " + r.output);
    }
  } else {
    dir_ = fs::absolute(request.choice).string();
  }
  const std::time_t now = std::time(nullptr);
  for (const auto& name : request.participants) {
    const auto publishes = request.must_publish.find(name);
    dds::check_enclave(dds::find_enclave(dir_, name), request.domain, now,
                       publishes == request.must_publish.end() ? std::vector<std::string>{} : publishes->second);
  }
}

MissionKeystore::~MissionKeystore() {
  if (made_in_.empty()) return;
  std::error_code ec;
  fs::remove_all(made_in_, ec);
}

}  // namespace swarm
