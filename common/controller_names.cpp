#include "common/controller_names.hpp"

#include <set>

namespace swarm {
namespace {

std::set<std::string>& names() {
  // Built on first use: a registration at static initialization in another file finds it.
  static std::set<std::string> known(kBuiltinControllers.begin(), kBuiltinControllers.end());
  return known;
}

}  // namespace

void note_controller_name(const std::string& name) { names().insert(name); }

std::vector<std::string> known_controller_names() { return {names().begin(), names().end()}; }

std::string known_controller_list() {
  std::string line;
  for (const auto& n : names()) line += (line.empty() ? "" : ", ") + n;
  return line;
}

}  // namespace swarm
