#pragma once
/// Recording of a run (recording.proto): the world writes it as the run goes, the
/// renderer and the live view read it. Plain structs here; Protobuf stays in the .cpp.
#include <cstdint>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "common/obstacle_geometry.hpp"
#include "common/summary.hpp"
#include "common/types.hpp"

namespace swarm {

/// The format of recording.proto's frames that this build writes and reads.
inline constexpr std::uint32_t kRecordingFormatVersion = 1;

/// A recording that cannot be read at all; what() names the file and what is wrong.
class RecordingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RecordedObstacle {
  int id = 0;
  /// Its shape at the start (m, mission frame).
  Shape shape;
  /// It moves: RecordedStep::obstacles holds its centre at every recorded step.
  bool moving = false;
};

struct RecordedTarget {
  int id = 0;
  /// Start position (m).
  Vec2 start{0.0, 0.0};
  double body_radius = 0.0;
};

/// What a recording knows of its mission, enough to draw it without the scenario file.
struct RecordingHeader {
  std::string scenario;
  std::string controller;
  std::uint64_t seed = 0;
  /// Field size (m) and its grid: cols x rows cells of side cell_length (m).
  double field_width = 0.0;
  double field_height = 0.0;
  double cell_length = 0.0;
  int cols = 0;
  int rows = 0;
  /// Sensing range R and robot body radius (m).
  double sensing_range = 0.0;
  double body_radius = 0.0;
  int robots = 0;
  std::vector<RecordedObstacle> obstacles;
  std::vector<RecordedTarget> targets;
  /// Trapping ring radius R_s (m); 0: no trapping.
  double ring_radius = 0.0;
  /// Cells inside static obstacles (they need no visit).
  std::vector<CellIndex> blocked_cells;
  int free_cells = 0;
  /// A step frame every this many steps.
  Step every = 1;
  std::string mission_args;
  Step max_steps = 0;
};

/// One robot at a recorded step (ground truth).
struct RecordedRobot {
  /// Position (m) and heading (rad), mission frame.
  Pose2 pose;
  /// The mode its agent reported with the command that moved it here.
  AgentMode mode = AgentMode::kSearching;
  bool alive = true;
};

struct RecordedEvent {
  enum class Kind { kFailure, kReturn, kRobotContact, kTargetContact, kObstacleContact, kDetection };
  Kind kind = Kind::kFailure;
  Step step = 0;
  int robot = -1;
  /// The other robot, the target or the obstacle (-1: none).
  int other = -1;
  /// kFailure: its kind ("kill", "stop", "motors", "blind", "lost").
  std::string text;
};

/// Name of an event kind ("failure", "return", "robot_contact", ...).
const char* event_kind_name(RecordedEvent::Kind kind);

struct RecordedStep {
  Step step = 0;
  /// By robot id.
  std::vector<RecordedRobot> robots;
  /// Cells visited since the previous recorded step, once per visit.
  std::vector<CellIndex> visits;
  /// Positions (m) of the targets and of the moving obstacles' centres, in header order.
  std::vector<Vec2> targets;
  std::vector<Vec2> obstacles;
  std::vector<RecordedEvent> events;
  /// The owner of every cell when it changed since the previous recorded step, run-length
  /// coded (owner, count, owner, count, ... in cell order; the counts make up the grid);
  /// empty: unchanged.
  std::vector<std::uint32_t> owner_runs;
  /// Free cells visited at least once so far (ground truth).
  int covered_cells = 0;
};

struct Recording {
  RecordingHeader header;
  std::vector<RecordedStep> steps;
  /// The summary the run ended with (to_json text); none if the run did not end.
  std::optional<std::string> summary_json;
  /// Set when the file ends in a cut or unreadable frame: what was dropped.
  std::string warning;
};

/// The state of a recorded run at one of its steps, rebuilt from the frames up to it.
class ReplayState {
 public:
  /// Keeps a reference to `header`, and current() points into the recording's steps:
  /// the recording must outlive the state, its steps unchanged.
  explicit ReplayState(const RecordingHeader& header);
  explicit ReplayState(RecordingHeader&&) = delete;
  /// Applies the next recorded step (steps in recording order).
  void apply(const RecordedStep& step);
  /// The last applied step (nothing before the first).
  const RecordedStep* current() const { return current_; }
  /// Visits per cell so far (ground truth).
  const std::vector<std::uint32_t>& visits() const { return visits_; }
  /// Cell owners (the Voronoi partition the robots search by).
  const std::vector<RobotId>& owners() const { return owners_; }
  bool free(CellIndex c) const { return free_[c] != 0; }
  int covered_cells() const { return covered_; }
  /// The metrics of docs/spec.md, recomputed from the visits (to check a recording against its
  /// summary): % covered, % of free cells visited twice or more, redundancy.
  double coverage_pct() const;
  double recovered_rate_pct() const;
  double redundancy() const;
  /// The first applied step at which every free cell was covered, and the applied step
  /// before it: full coverage came in (before, step] (one step apart with --record-every 1).
  std::optional<Step> full_coverage_step() const { return full_step_; }
  std::optional<Step> step_before_full_coverage() const { return before_full_; }

 private:
  const RecordingHeader* header_;
  std::vector<std::uint8_t> free_;
  std::vector<std::uint32_t> visits_;
  std::vector<RobotId> owners_;
  const RecordedStep* current_ = nullptr;
  int covered_ = 0;
  std::uint64_t total_visits_ = 0;
  std::optional<Step> full_step_;
  std::optional<Step> before_full_;
};

/// Reads a recording up to its last good frame: a cut or corrupt tail is dropped and
/// named in `warning`.
/// @throws RecordingError if the file cannot be read or has no valid header.
Recording read_recording(const std::string& path);

/// The same, of the bytes of a recording; `name` names it in messages.
/// @throws RecordingError if the bytes have no valid header.
Recording parse_recording(const std::string& bytes, const std::string& name);

/// Reads a recording that is still being written, a frame at a time (the live view).
class RecordingTail {
 public:
  explicit RecordingTail(std::string path) : path_(std::move(path)) {}
  /// Reads the frames that `bytes` complete (they follow those fed before) into `into`.
  /// @returns the number of step frames added.
  /// @throws RecordingError if the first frame is not a valid header.
  std::size_t feed(const std::string& bytes, Recording& into);
  /// Reads the frames completed since the last call into `into` (the header first). A
  /// frame not yet complete waits for the next call; a corrupt one ends the tail (and
  /// sets into.warning). A file written anew from its start (a resumed world) is read
  /// on past the frames already read.
  /// @returns the number of step frames added.
  /// @throws RecordingError if the file exists but its first frame is not a header.
  std::size_t poll(Recording& into);
  bool header_read() const { return header_read_; }
  bool broken() const { return broken_; }

 private:
  std::string path_;
  std::uint64_t offset_ = 0;
  std::string pending_;
  /// Frames taken into the recording so far (the header included), and frames to skip
  /// while the file, written anew, repeats them.
  std::size_t frames_taken_ = 0;
  std::size_t skip_ = 0;
  bool header_read_ = false;
  bool broken_ = false;
};

}  // namespace swarm
