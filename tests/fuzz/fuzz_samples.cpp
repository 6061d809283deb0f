// libFuzzer target: the sample validators of idl/dds/convert.hpp behind Fast CDR. The
// first byte picks a topic; the rest is the serialized payload a peer could send. Every
// input must deserialize to a sample that is accepted or rejected with a reason, or fail
// to deserialize: no crash, no exception, no sanitizer report.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "idl/dds/convert.hpp"
#include "idl/dds/dds_node.hpp"
#include "swarmPubSubTypes.h"

namespace {

const swarm::dds::SampleLimits& limits() {
  static const swarm::dds::SampleLimits l = [] {
    swarm::MissionConfig m;
    m.field = swarm::FieldSpec{20.0, 20.0};
    m.robots.count = 5;
    swarm::TargetSpec t;
    t.id = 7;
    m.targets.push_back(t);
    m.obstacle_sensing.rays = 32;
    return swarm::dds::limits_of(m, 18 * 18);
  }();
  return l;
}

template <class PubSub, class Sample>
void check(const std::uint8_t* data, std::size_t size) {
  if (size < 4) return;  // not even the encapsulation header
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  swarm::dds::GuardedPubSubType<PubSub> type;  // as the nodes register it
  Sample sample;
  if (!type.deserialize(&payload, &sample)) return;  // not a sample: DDS drops it
  (void)swarm::dds::from_sample(sample, limits());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t topic = data[0] % 5;
  ++data;
  --size;
  using namespace swarm_dds;
  switch (topic) {
    case 0: check<SensingPubSubType, Sensing>(data, size); break;
    case 1: check<CommandPubSubType, Command>(data, size); break;
    case 2: check<RobotStatePubSubType, RobotState>(data, size); break;
    case 3: check<CoveragePubSubType, Coverage>(data, size); break;
    default: check<TargetReportPubSubType, TargetReport>(data, size); break;
  }
  return 0;
}
