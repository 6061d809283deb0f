#pragma once
/// Exit codes of every swarm-bc binary, named once: the launcher reads the
/// children's codes by these names, and scripts and systemd units may rely on
/// them.
namespace swarm {

/// The run (or the tool's job) ended as it should.
inline constexpr int kExitOk = 0;
/// Something failed at run time (DDS, a file that cannot be written, a lost
/// world).
inline constexpr int kExitError = 1;
/// Bad input: command line, scenario, checkpoint, host manifest, mission
/// sample.
inline constexpr int kExitBadInput = 2;
/// The run ended without what the scenario requires (full coverage, targets
/// trapped).
inline constexpr int kExitIncomplete = 3;
/// swarm_launch: a child crashed, a host failed, or the run timed out.
inline constexpr int kExitRunFailed = 4;
/// An agent declared dead while its process lived (a stop): a new process
/// (`swarm_agent --rejoin`) is to take over, with a new participant, and
/// rejoin. (The resumed participant itself was dropped by its peers meanwhile,
/// and Fast DDS 2.9.1 did not always match it again: one peer in about 15 runs
/// never got its samples.)
inline constexpr int kExitToRejoin = 75;
/// A wall-clock agent whose robot went silent for clock.robot_lost_after_s (its
/// bridge or computer died): it left the swarm, which takes over; no failed
/// run.
inline constexpr int kExitRobotLost = 76;
/// `swarm_agent --await-mission` refused the mission it was sent (another
/// version or build, or a mission it cannot run); systemd's unit does not
/// restart it for that.
inline constexpr int kExitMissionRefused = 77;
/// Stopped by SIGINT or SIGTERM before the run's end (128 + SIGINT, as shells
/// report).
inline constexpr int kExitInterrupted = 130;

}  // namespace swarm
