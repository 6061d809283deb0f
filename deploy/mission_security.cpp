#include "deploy/mission_security.hpp"

#include <unistd.h>

#include <ctime>
#include <filesystem>
#include <stdexcept>

#include "common/participant_ids.hpp"
#include "deploy/process.hpp"
#include "idl/dds/security.hpp"

namespace swarm {
namespace {

namespace fs = std::filesystem;

/// Making a keystore of a few hundred enclaves takes openssl a few seconds each hundred.
constexpr double kKeystoreToolTimeoutS = 600.0;

}  // namespace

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
    dds::check_enclave(dds::find_enclave(dir_, name), request.domain, now);
  }
}

MissionKeystore::~MissionKeystore() {
  if (made_in_.empty()) return;
  std::error_code ec;
  fs::remove_all(made_in_, ec);
}

}  // namespace swarm
