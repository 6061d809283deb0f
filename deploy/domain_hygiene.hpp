#pragma once
/// What keeps one host's DDS domains apart and clean between runs.
namespace swarm {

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
