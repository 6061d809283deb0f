#include "deploy/domain_hygiene.hpp"

#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>

namespace swarm {
namespace {

bool any_segment_file() {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/dev/shm", ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("fastrtps_", 0) == 0 && name.rfind("fastrtps_port", 0) != 0) return true;
  }
  return false;
}

}  // namespace

void clean_dead_shared_memory(int domain) {
  // Segments (and their locks) of dead participants: Fast DDS's own tool
  // (fastdds-tools). Once (in ctest, not reproduced since) a segment of a
  // just-stopped child was left behind, so a second pass follows when segment
  // files remain.
  for (int pass = 0; pass < 2; ++pass) {
    if (pass > 0) {
      if (!any_segment_file()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    if (std::system("fastdds shm clean > /dev/null 2>&1") != 0) spdlog::debug("'fastdds shm clean' failed");
  }
  // Port files of this domain that no live process holds: a port is in use
  // while some process holds the flock of its "_el" file (Fast DDS's
  // RobustExclusiveLock). The tool above leaves port files whose processes were
  // killed before they made that file.
  const int first = 7400 + 250 * domain;
  const std::regex port_file(R"(^(sem\.)?fastrtps_port(\d+)(_el|_mutex)?$)");
  std::set<int> ports;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/dev/shm", ec)) {
    std::smatch m;
    const std::string name = entry.path().filename().string();
    if (!std::regex_match(name, m, port_file)) continue;
    const int port = std::stoi(m[2].str());
    if (port >= first && port < first + 250) ports.insert(port);
  }
  for (int port : ports) {
    const std::string base = "/dev/shm/fastrtps_port" + std::to_string(port);
    const int lock = open((base + "_el").c_str(), O_RDWR | O_CLOEXEC);
    if (lock >= 0 && flock(lock, LOCK_EX | LOCK_NB) != 0) {
      close(lock);  // held by a live participant
      continue;
    }
    for (const std::string& f : {base, base + "_el", "/dev/shm/sem.fastrtps_port" + std::to_string(port) + "_mutex"}) {
      std::filesystem::remove(f, ec);
    }
    if (lock >= 0) close(lock);
  }
}

std::optional<PortRange> ephemeral_ports() {
  std::ifstream in("/proc/sys/net/ipv4/ip_local_port_range");
  PortRange range;
  if (!(in >> range.first >> range.last) || range.first > range.last) return std::nullopt;
  return range;
}

std::string ephemeral_overlap_warning(int domain, const PortRange& ports) {
  const auto ephemeral = ephemeral_ports();
  if (!ephemeral || !ports.overlaps(*ephemeral)) return {};
  return "DDS domain " + std::to_string(domain) + " listens on UDP ports " + std::to_string(ports.first) + ".." +
         std::to_string(ports.last) + ", within this host's ephemeral range " + std::to_string(ephemeral->first) +
         ".." + std::to_string(ephemeral->last) +
         " (net.ipv4.ip_local_port_range): another socket may take one first, and participants that Fast DDS "
         "then moves to other ports may never find each other; a domain whose ports lie below " +
         std::to_string(ephemeral->first) + " avoids it";
}

DomainLock::DomainLock(int domain) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("swarm-bc-domain-" + std::to_string(domain) + ".lock")).string();
  fd_ = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0 || flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    if (fd_ >= 0) close(fd_);
    fd_ = -1;
    throw std::runtime_error("DDS domain " + std::to_string(domain) +
                             " is in use by another swarm_launch on this host; "
                             "pick another with --domain");
  }
}
DomainLock::~DomainLock() {
  if (fd_ >= 0) close(fd_);
}

}  // namespace swarm
