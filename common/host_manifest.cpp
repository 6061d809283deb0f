#include "common/host_manifest.hpp"

#include <arpa/inet.h>

#include <sstream>
#include <stdexcept>

namespace swarm {

const char* to_string(DiscoveryProfile profile) {
  switch (profile) {
    case DiscoveryProfile::kLoopback:
      return "loopback";
    case DiscoveryProfile::kLan:
      return "lan";
    case DiscoveryProfile::kDiscoveryServer:
      return "discovery-server";
  }
  return "?";
}

DiscoveryProfile discovery_profile_from(const std::string& name) {
  for (auto p : {DiscoveryProfile::kLoopback, DiscoveryProfile::kLan, DiscoveryProfile::kDiscoveryServer}) {
    if (name == to_string(p)) return p;
  }
  throw std::invalid_argument("unknown discovery profile '" + name + "' (loopback, lan or discovery-server)");
}

const HostSpec& HostManifest::host(const std::string& name) const {
  for (const auto& h : hosts) {
    if (h.name == name) return h;
  }
  throw std::out_of_range(source + ": no host named '" + name + "'");
}

std::vector<int> HostManifest::robots_on(const std::string& host) const {
  std::vector<int> robots;
  for (const auto& [robot, h] : robot_host) {
    if (h == host) robots.push_back(robot);
  }
  return robots;
}

bool is_ipv4_address(const std::string& text) {
  in_addr a{};
  return inet_pton(AF_INET, text.c_str(), &a) == 1;
}

std::vector<int> parse_robot_ranges(const std::string& text) {
  std::vector<int> robots;
  std::istringstream in(text);
  std::string part;
  auto number = [&text](const std::string& s) {
    std::size_t used = 0;
    int v = -1;
    try {
      v = std::stoi(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != s.size() || s.empty() || v < 0) {
      throw std::invalid_argument("robots '" + text + "': '" + s + "' is not a robot id (ids: 0, 1, ...)");
    }
    return v;
  };
  while (std::getline(in, part, ',')) {
    while (!part.empty() && part.front() == ' ') part.erase(0, 1);
    while (!part.empty() && part.back() == ' ') part.pop_back();
    const auto dash = part.find('-');
    if (dash == std::string::npos) {
      robots.push_back(number(part));
      continue;
    }
    const int first = number(part.substr(0, dash));
    const int last = number(part.substr(dash + 1));
    if (last < first) throw std::invalid_argument("robots '" + text + "': range " + part + " runs backwards");
    for (int r = first; r <= last; ++r) robots.push_back(r);
  }
  if (robots.empty()) throw std::invalid_argument("robots '" + text + "': no robot ids");
  return robots;
}

}  // namespace swarm
