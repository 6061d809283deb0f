#pragma once
/// What keeps one host's DDS domains apart and clean between runs.
#include <optional>
#include <string>

#include "common/participant_ids.hpp"

namespace swarm {

/// This host's ephemeral UDP/TCP ports (net.ipv4.ip_local_port_range), if readable.
std::optional<PortRange> ephemeral_ports();

/// A warning if `ports` (mission_ports) lie in the host's ephemeral range, else empty:
/// there any process's outgoing socket may take one of them first. Fast DDS then
/// silently listens on another port, and two participants moved so never find each
/// other (200 agents on domain 150: three agents never did, docs/hosts.md).
std::string ephemeral_overlap_warning(int domain, const PortRange& ports);

/// Removes the /dev/shm files of Fast DDS participants that no longer run:
/// segments through `fastdds shm clean`, and port files of `domain` whose lock
/// no process holds. Files of live participants are left alone.
void clean_dead_shared_memory(int domain);

/// Holds an exclusive lock on a DDS domain for this host's swarm_launch runs.
class DomainLock {
 public:
  /// @throws std::runtime_error if another swarm_launch on this host holds it.
  explicit DomainLock(int domain);
  ~DomainLock();
  DomainLock(const DomainLock&) = delete;
  DomainLock& operator=(const DomainLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace swarm
