#pragma once
/// swarm_launch --security: the keystore a mission runs with (docs/security.md), made
/// fresh (auto) or given, and checked for every participant the launcher starts before
/// any of them does.
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "deploy/process.hpp"

namespace swarm {

/// What --security asks for.
struct MissionSecurityRequest {
  /// "auto" (a fresh keystore for this mission), a keystore folder, or empty (off).
  std::string choice;
  int robots = 0;
  int domain = 0;
  /// The participants the launcher starts here, by enclave name (idl/dds/security.hpp):
  /// each must have a valid enclave.
  std::vector<std::string> participants;
  /// Topics some of them must be allowed to publish beyond what every keystore grants
  /// them, by enclave name (the world's swarm/coverage_relay when it relays the deltas).
  std::map<std::string, std::vector<std::string>> must_publish;
  /// scripts/keystore (auto only).
  std::string keystore_tool;
};

/// The keystore of a mission; a made one is removed with it.
class MissionKeystore {
 public:
  /// Makes (auto) or checks the keystore: every participant's enclave found, its
  /// certificate valid now, its documents signed by the keystore's CAs and for `domain`.
  /// @throws std::runtime_error naming the file and the fault, or the tool's error.
  explicit MissionKeystore(const MissionSecurityRequest& request);
  ~MissionKeystore();
  MissionKeystore(const MissionKeystore&) = delete;
  MissionKeystore& operator=(const MissionKeystore&) = delete;

  /// The absolute path every process gets as --security.
  const std::string& dir() const { return dir_; }
  /// Whether it was made for this mission (and is removed at the end).
  bool made() const { return !made_in_.empty(); }

 private:
  std::string dir_;
  std::string made_in_;
};

/// The enclave names of a mission's participants that this launcher starts.
std::vector<std::string> launched_enclaves(int robots, bool bridges, bool start_agents);

class HostPlan;
struct Role;

/// The enclave of a mission's role (idl/dds/security.hpp): the world, an agent, a bridge.
std::string enclave_of(const Role& role);

/// With a host manifest: every host gets a copy of its own processes' enclaves only (a
/// robot computer never holds another robot's key), in a folder of its own, which its
/// processes then get as --security. The copies are removed with this object.
class HostEnclaves {
 public:
  /// Copies the enclaves of `keystore` through each host's prefix (ssh or a namespace).
  /// `await_agents`: the agents are not started here, and the world's host also gets the
  /// launcher's enclave (its mission publisher).
  /// @throws std::runtime_error naming the host that could not take its copy.
  HostEnclaves(const std::string& keystore, HostPlan& plan, bool await_agents);
  ~HostEnclaves();
  HostEnclaves(const HostEnclaves&) = delete;
  HostEnclaves& operator=(const HostEnclaves&) = delete;

  /// Host name -> the enclaves it got, for the log.
  const std::vector<std::pair<std::string, std::vector<std::string>>>& given() const { return given_; }

 private:
  std::vector<std::pair<std::string, std::vector<std::string>>> given_;
  /// Where each host's copy is, to remove it.
  std::vector<std::pair<HostAccess, std::string>> copies_;
};

}  // namespace swarm
