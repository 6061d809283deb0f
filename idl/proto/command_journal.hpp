#pragma once
/// The world's checkpoint: a journal of the commands it applied, step by step
/// (checkpoint.proto). The world's state is a pure function of the mission and these
/// commands in lockstep, so `swarm_world --resume` replays them to the step it died at.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "common/types.hpp"

namespace swarm {

/// A checkpoint that cannot be used; what() names the file and what is wrong.
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The commands of one step, indexed by robot id; no value: the robot held still.
using StepCommands = std::vector<std::optional<VelocityCommand>>;

/// What the world decided at one step: the commands it applied, and the robots it
/// declared lost then (WorldSim::declare_lost, before the step's advance).
struct JournalStep {
  StepCommands commands;
  std::vector<RobotId> lost;
  /// At an exchange step: whether the replicas of the agents that sent commands held
  /// equal digests (WorldSim::record_replica_check); none: not checked.
  std::optional<bool> replicas_agree;
  /// Lost robots that asked to come back, and the step each is back from
  /// (WorldSim::schedule_return).
  std::vector<std::pair<RobotId, Step>> returns;
};

struct CommandJournal {
  /// The mission arguments of the run that wrote it.
  std::string mission;
  int robots = 0;
  /// Steps 0, 1, 2, ... in order: entry k holds the commands applied at step k.
  std::vector<JournalStep> steps;
  /// Bytes up to the end of the last good frame (a resumed world appends from there).
  std::uint64_t good_bytes = 0;
  /// Set when the file ends in a cut or unreadable frame: what was dropped.
  std::string warning;
};

/// Reads a journal up to its last good frame (a cut or corrupt tail is dropped and named
/// in `warning`, never trusted).
/// @throws CheckpointError if the file cannot be read or its header is missing or bad.
CommandJournal read_command_journal(const std::string& path);

/// Appends steps to a journal; buffered, written out by flush() (and the destructor).
class CommandJournalWriter {
 public:
  /// Starts a new journal at `path` (replacing any file there) with its header.
  /// @throws CheckpointError if the file cannot be written.
  CommandJournalWriter(const std::string& path, const std::string& mission, int robots);
  /// Goes on with the journal `read` from `path`: drops what follows its last good frame.
  /// @throws CheckpointError if the file cannot be written.
  CommandJournalWriter(const std::string& path, const CommandJournal& read);
  ~CommandJournalWriter();
  CommandJournalWriter(const CommandJournalWriter&) = delete;
  CommandJournalWriter& operator=(const CommandJournalWriter&) = delete;

  /// Records what was decided at `step` (the next step after the last one recorded).
  void append(Step step, const JournalStep& decided);
  /// Writes what was appended since the last flush to the file (the page cache keeps it
  /// if this process is killed; no fsync).
  /// @throws CheckpointError if the write fails.
  void flush();

 private:
  int fd_ = -1;
  std::string path_;
  std::string pending_;
};

}  // namespace swarm
