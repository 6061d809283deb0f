#pragma once
/// The world's side of the recording (idl/proto/recording.hpp): a WorldSim run written as
/// it goes. Here, not in swarm_scenario_io, so that the codec does not link the world.
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "common/summary.hpp"
#include "common/types.hpp"
#include "idl/proto/recording.hpp"
#include "world/core/world_sim.hpp"

namespace swarm {

/// Writes a recording of a WorldSim run as it goes: the header at construction, a step
/// frame every `every` steps (visits and events accumulated in between), the summary at
/// finish(). Every frame is written out at once, so a killed run leaves a readable file.
class RunRecorder {
 public:
  /// Writes the header and the frame of the current step (step 0, or a resumed one).
  /// @throws RecordingError if the file cannot be written or `every` is 0.
  RunRecorder(const std::string& path, const WorldSim& sim, Step every, const std::string& mission_args);
  ~RunRecorder();
  RunRecorder(const RunRecorder&) = delete;
  RunRecorder& operator=(const RunRecorder&) = delete;

  /// After each WorldSim::advance: `commands` are the ones applied (for the modes).
  /// @throws RecordingError if the write fails.
  void record(const WorldSim& sim, const std::vector<std::optional<VelocityCommand>>& commands);
  /// Writes the frame of the current step now, unless it is written (a run stopped
  /// between two frames of --record-every).
  /// @throws RecordingError if the write fails.
  void write_current(const WorldSim& sim);
  /// Writes the summary (after the last step's frame).
  /// @throws RecordingError if the write fails.
  void finish(const RunSummary& summary);

 private:
  void collect(const WorldSim& sim);
  void write_step(const WorldSim& sim);
  void write(const std::string& frame);

  int fd_ = -1;
  std::string path_;
  Step every_ = 1;
  Step last_written_ = 0;
  bool any_written_ = false;
  std::vector<AgentMode> modes_;
  std::vector<CellIndex> visits_;
  std::vector<RecordedEvent> events_;
  std::vector<bool> alive_;
  std::size_t failures_seen_ = 0;
  std::size_t detections_seen_ = 0;
  std::set<std::pair<RobotId, RobotId>> robot_contacts_;
  std::set<std::pair<RobotId, int>> target_contacts_;
  std::set<std::pair<RobotId, int>> obstacle_contacts_;
  std::vector<RobotId> owners_written_;
  bool owners_may_change_ = true;
};

}  // namespace swarm
