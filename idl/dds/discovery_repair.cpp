#include "idl/dds/discovery_repair.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace swarm::dds {
namespace {
constexpr const char* kTag = "swarm-repair/1";
}  // namespace

std::vector<std::uint8_t> encode_repair_request(const RepairRequest& request) {
  std::string text = std::string(kTag) + " " + std::to_string(request.generation);
  const std::size_t count = std::min(request.lacking.size(), kMaxRepairNames);
  for (std::size_t i = 0; i < count; ++i) {
    const std::string& name = request.lacking[i];
    if (name.empty() || name.find_first_of(" \t\n") != std::string::npos) {
      throw std::invalid_argument("repair request: participant name '" + name + "' is empty or holds a space");
    }
    text += " " + name;
  }
  return {text.begin(), text.end()};
}

std::optional<RepairRequest> decode_repair_request(const std::vector<std::uint8_t>& user_data) {
  std::istringstream in(std::string(user_data.begin(), user_data.end()));
  std::string tag;
  std::string generation;
  if (!(in >> tag >> generation) || tag != kTag) return std::nullopt;
  RepairRequest request;
  try {
    std::size_t used = 0;
    const unsigned long value = std::stoul(generation, &used);
    if (used != generation.size() || value > UINT32_MAX) return std::nullopt;
    request.generation = static_cast<std::uint32_t>(value);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  for (std::string name; in >> name && request.lacking.size() < kMaxRepairNames;) request.lacking.push_back(name);
  return request;
}

bool names(const RepairRequest& request, const std::string& name) {
  return std::any_of(request.lacking.begin(), request.lacking.end(),
                     [&](const std::string& n) { return n == name; });
}

}  // namespace swarm::dds
