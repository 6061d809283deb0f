// libFuzzer target: the replica snapshot a restarted agent takes from a peer (topic
// swarm/snapshot, idl/proto/snapshot.proto). Every input must be refused with a reason
// by decode_snapshot or by AgentCore::restore, or be restored: no crash, no exception
// other than the documented std::invalid_argument, no sanitizer report.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "agent/core/agent_core.hpp"
#include "idl/proto/scenario_loader.hpp"
#include "idl/proto/snapshot_codec.hpp"

namespace {

const swarm::MissionConfig& mission() {
  static const swarm::MissionConfig m = [] {
    swarm::MissionConfig c = swarm::default_scenario();
    c.field = swarm::FieldSpec{6.0, 6.0};
    c.robots.count = 3;
    return c;
  }();
  return m;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::vector<std::uint8_t> bytes(data, data + size);
  const swarm::DecodedSnapshot decoded = swarm::decode_snapshot(bytes, mission().robots.count);
  if (!decoded.value) return 0;
  swarm::AgentCore fresh(mission(), decoded.value->joiner);
  try {
    fresh.restore(*decoded.value);
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
