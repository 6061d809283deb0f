#include "agent/core/controller.hpp"

#include <stdexcept>

#include "agent/core/apf_controller.hpp"
#include "agent/core/bc_controller.hpp"
#include "agent/core/grn_controller.hpp"

namespace swarm {

std::vector<std::string> controller_names() { return {"bc", "grn", "apf"}; }

std::unique_ptr<Controller> make_controller(const ControllerSpec& spec, const Grid& grid) {
  if (spec.name == "bc") return std::make_unique<BcController>(spec.bc, grid);
  if (spec.name == "apf") return std::make_unique<ApfController>(spec.bc, grid);
  if (spec.name == "grn") return std::make_unique<GrnController>(spec.grn, spec.bc, grid);
  std::string known;
  for (const auto& n : controller_names()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown controller '" + spec.name + "' (known: " + known + ")");
}

}  // namespace swarm
