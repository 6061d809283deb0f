// libFuzzer target: the scenario parser (Protobuf text format and every range check).
// Any input must give a mission or a ScenarioError naming what is wrong: no crash, no
// other exception, no sanitizer report.
#include <cstddef>
#include <cstdint>
#include <string>

#include "idl/proto/scenario_loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    swarm::MissionConfig m = swarm::parse_scenario(text, "fuzz");
    swarm::expand_random_failures(m);
  } catch (const swarm::ScenarioError&) {
    // a clear rejection: what the parser must do with bad input
  }
  return 0;
}
