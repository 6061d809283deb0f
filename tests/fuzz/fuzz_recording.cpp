// libFuzzer target: a recording file (idl/proto/recording.proto) as swarm_render and the
// live view read it. Every input must be read up to its last good frame or refused with
// RecordingError, and replaying what was read must stay in bounds: no crash, no other
// exception, no sanitizer report.
#include <cstddef>
#include <cstdint>
#include <string>

#include "idl/proto/recording.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  swarm::Recording rec;
  try {
    rec = swarm::parse_recording(std::string(reinterpret_cast<const char*>(data), size), "fuzz");
  } catch (const swarm::RecordingError&) {
    return 0;
  }
  swarm::ReplayState replay(rec.header);
  for (const auto& step : rec.steps) replay.apply(step);
  (void)replay.recovered_rate_pct();
  (void)replay.redundancy();
  return 0;
}
