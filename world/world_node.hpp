#pragma once
/// The simulator's DDS node: a thin lockstep driver around WorldSim. It publishes each
/// live robot's sensing on its own topic, waits for every live robot's command (or the
/// timeout), integrates one step, and publishes a tick for observers.
#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/link_model.hpp"
#include "common/mission.hpp"
#include "common/rng.hpp"
#include "common/summary.hpp"
#include "idl/dds/convert.hpp"
#include "idl/dds/dds_node.hpp"
#include "idl/dds/static_discovery.hpp"
#include "idl/proto/command_journal.hpp"
#include "world/run_recorder.hpp"
#include "swarmPubSubTypes.h"
#include "world/core/world_sim.hpp"

namespace swarm {

struct WorldNodeOptions {
  /// Give up if the agents have not all matched within this time (s).
  double discovery_timeout_s = 60.0;
  /// A step starts at most this often (wall clock; zero: as fast as the agents go).
  std::chrono::milliseconds step_period{0};
  /// Called after every step with (step, coverage %, live robots).
  std::function<void(Step, double, int)> progress;
  /// Journal of the applied commands (the checkpoint), written to this file; empty: none.
  std::string checkpoint_path;
  /// Steps between two writes of the journal (1 .. kMaxCheckpointEvery): a killed world
  /// loses at most this many steps of it, which the agents' command history still holds.
  Step checkpoint_every = 32;
  /// Replay this checkpoint before running (a restarted world), and go on writing it.
  std::string resume_path;
  /// The mission arguments (scenario, seed, overrides): a checkpoint is resumed only by
  /// a world started with the same.
  std::string mission_args;
  /// Recording of the run (recording.proto), written as it goes; empty: none. A resumed
  /// world writes it anew from step 0 (it replays the checkpoint).
  std::string record_path;
  /// A step frame every this many steps.
  Step record_every = 1;
};

/// Below the agents' command history (64 samples per robot, profile agent_writer).
inline constexpr Step kMaxCheckpointEvery = 48;

class WorldNode {
 public:
  /// Creates the participant and every endpoint.
  /// @throws std::runtime_error if an entity cannot be created.
  WorldNode(const MissionConfig& mission, WorldNodeOptions options);

  /// Waits for the agents, runs the mission to its end and returns the summary (ground
  /// truth): in lockstep, or on the wall clock (clock { mode: WALL }, run_wall).
  /// @throws std::runtime_error if discovery times out (lockstep).
  RunSummary run();
  /// Asks run() to end after the current step (thread- and signal-safe).
  void stop() { stop_requested_ = true; }
  /// True if run() ended because stop() was called.
  bool stopped() const { return stop_requested_; }
  /// Seconds the lockstep run waited for every agent to be matched (0 on the wall clock).
  double discovery_seconds() const { return discovery_s_; }
  /// What the lockstep steps alone cost this process, and the samples its readers took
  /// meanwhile (dds::steps_usage; "steps_samples_taken"); empty on the wall clock.
  std::map<std::string, double> steps_usage() const { return steps_usage_; }
  /// Samples this world's readers took so far, per topic.
  dds::TakenByTopic samples_taken() const {
    return {{dds::kCommandTopic, commands_inbox_.taken()},
            {dds::kRobotStateTopic, liveliness_watch_.taken()},
            {dds::kCoverageTopic, deltas_inbox_.taken()}};
  }
  /// Their CDR bytes, for the command topic and the relayed deltas (whose mean size
  /// scripts/bench speed pads the relayed floor's deltas to).
  dds::TakenByTopic bytes_taken() const {
    return {{dds::kCommandTopic, commands_inbox_.bytes_taken()}, {dds::kCoverageTopic, deltas_inbox_.bytes_taken()}};
  }

 private:
  RunSummary run_lockstep();
  /// The wall-clock world (world/world_node_wall.cpp): every period of 1 / rate_hz s it
  /// integrates the newest command each robot sent (none, or one older than
  /// stale_after_s: the robot holds still, as a robot's watchdog would), publishes the
  /// sensing with the scenario's noise, and never waits for an agent.
  RunSummary run_wall();
  /// Wall-clock mode: files the commands that came (through the simulated link) as each
  /// robot's newest, by step.
  void take_newest_commands(double now_s);
  /// The sensing of robot `i` with the scenario's noise (NoiseSpec).
  SensingFrame noisy_sensing(RobotId i);
  /// Waits until every live robot's agent is matched (its command writer and sensing
  /// reader) and, at a lockstep start (not resumed), has said it is ready
  /// (dds::ready_announcement), at most discovery_timeout_s. @returns false on timeout.
  bool agents_matched_within_timeout();
  /// agents_matched_within_timeout, or @throws std::runtime_error naming what is missing.
  void wait_for_agents();
  /// What agents_matched_within_timeout has of what it waits for, for the logs.
  std::string agents_report(const std::vector<RobotId>& live, bool ready_needed) const;
  /// Whether the agents' ready announcements are waited for: at a lockstep start, not
  /// on resuming (the agents said so long ago) nor on the wall clock (no agent waits).
  bool ready_needed() const;
  /// Before step 0: files the agents' ready announcements; any other command sample
  /// then is counted and logged as rejected.
  void take_ready_announcements();
  /// Replays options_.resume_path into the simulation and opens the journal to go on.
  /// @throws CheckpointError if the checkpoint is unreadable or of another mission.
  void resume();
  /// Opens the recording (options_.record_path) at the current step, if one is asked for.
  /// @throws RecordingError if it cannot be written.
  void start_recording();
  /// Records the commands applied at step `k` in the journal (written every
  /// checkpoint_every steps).
  void journal(Step k, const JournalStep& decided);
  void publish_step(dds::Phase phase);
  /// Tells the stopped robots whose notice is due by step `now` (all of them if none
  /// given) that they were declared dead: one frame of phase kDeclaredDead each.
  void notify_declared_dead(std::optional<Step> now);
  /// After the final frame: waits (at most 3 s in all) until the sensing writer of each
  /// live robot that sent no command for it (`goodbyes`) has the frame acknowledged.
  void await_final_frames(const StepCommands& goodbyes);
  /// The commands for step `k` of the robots in `live` (indexed by robot id), waiting at
  /// most `timeout`; a robot that sent none in time has no value. A robot whose lease
  /// expired is not waited for: without a command it is lost.
  JournalStep collect_commands(Step k, const std::vector<RobotId>& live, std::chrono::steady_clock::duration timeout);
  /// Whether a robot not yet heard from at this step is still waited for: not if its
  /// agent never showed up, nor once its lease (in `gone`: since when) has been expired
  /// for kLostGrace (a lease that comes back within it was a late assertion).
  bool still_waited_for(RobotId i, const std::map<int, double>& gone, double now_s) const;
  /// Lockstep.coverage_relay, at exchange step `k`: waits (at most command_timeout_ms)
  /// for the delta of step `k` of every robot of `live` still waited for, then writes
  /// every delta that came, of any step, to all agents in one bundle. A delta from a
  /// writer that does not speak for its robot is counted and logged as rejected.
  /// @throws std::runtime_error if the bundle cannot be written.
  void relay_deltas(Step k, const std::vector<RobotId>& live);
  /// The step and command of a received sample if it is valid and from the writer that
  /// speaks for its robot; counts and logs a rejection otherwise.
  std::optional<std::pair<Step, VelocityCommand>> checked_command(const dds::Received<swarm_dds::Command>& received);
  /// Validates one received command and files it: for step `k` into `commands`, for a
  /// later step (within the agents' history) into early_commands_; counts a rejection.
  void file_command(const dds::Received<swarm_dds::Command>& received, Step k, const std::vector<bool>& expected,
                    StepCommands& commands);
  /// At an exchange step `k`: whether the digests the live agents sent with their
  /// commands are all equal (none: not an exchange step, or fewer than two); logs when
  /// that changes.
  std::optional<bool> replicas_agree(Step k, const std::vector<RobotId>& live, const StepCommands& commands);
  /// Lost robots whose agent asked to come back (it announced a step from its loss on,
  /// and its lease runs): each is back after the next exchange; the decision goes into
  /// `decided` (journaled) and the robot gets a kAdmitted frame naming that exchange.
  void admit_returning(Step k, JournalStep& decided);
  /// Applies what was decided at the current step (lost robots, then the commands).
  void apply(const JournalStep& decided);
  /// Before step `k` + 1: waits (at most discovery_timeout_s) until every robot back then
  /// (restarted, or stopped and gone on) announced that its agent is ready; one that did
  /// not is lost once back.
  void wait_for_rejoining(Step k);

  MissionConfig mission_;
  WorldNodeOptions options_;
  WorldSim sim_;
  dds::SampleLimits limits_;
  // The listener outlives the participant (see AgentNode).
  dds::Waker waker_;
  dds::Inbox<swarm_dds::Command> commands_inbox_;
  dds::Inbox<swarm_dds::Coverage> deltas_inbox_;
  /// Wall-clock mode: the swarm's e-stop (every robot holds still while it is on).
  dds::Inbox<swarm_dds::EStop> estop_inbox_;
  bool estop_ = false;
  /// The agents' robot_state writers carry their liveliness: when each lease expired.
  dds::LivelinessWatch liveliness_watch_;
  /// Static endpoint discovery's plan (empty without --static-discovery): before
  /// participant_, which is made with it.
  dds::EndpointPlan endpoint_plan_;
  /// Before participant_: it hears of that participant's discoveries until it is gone.
  dds::ParticipantRoster roster_;
  dds::Participant participant_;
  std::vector<eprosima::fastdds::dds::DataWriter*> sensing_writers_;
  eprosima::fastdds::dds::DataWriter* tick_writer_ = nullptr;
  eprosima::fastdds::dds::DataReader* command_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* state_reader_ = nullptr;
  /// Lockstep.coverage_relay: the agents' deltas in (deltas_inbox_), the bundles out.
  dds::WriterBinding delta_binding_;
  eprosima::fastdds::dds::DataReader* delta_reader_ = nullptr;
  eprosima::fastdds::dds::DataWriter* relay_writer_ = nullptr;
  std::atomic<bool> stop_requested_{false};
  double discovery_s_ = 0.0;
  std::map<std::string, double> steps_usage_;
  std::int64_t rejected_samples_ = 0;
  /// Robots stopped on schedule and the step at which they go on (SIGCONT) and get told.
  std::vector<std::pair<RobotId, Step>> dead_notices_;
  /// Which writer speaks for which robot on the command topic.
  dds::WriterBinding command_binding_;
  /// Samples each agent rejected so far (from its latest command).
  std::map<RobotId, std::int64_t> agent_rejected_;
  /// Commands for steps after the one being collected (a resumed world receives the
  /// agents' command history at once): step -> robot -> command.
  std::map<Step, std::map<RobotId, VelocityCommand>> early_commands_;
  std::unique_ptr<CommandJournalWriter> journal_;
  std::unique_ptr<RunRecorder> recorder_;
  /// Replica digests sent with the commands: step -> robot -> digest.
  std::map<Step, std::map<RobotId, std::uint64_t>> digests_;
  bool replicas_agreed_last_ = true;
  /// Robots declared lost and not back, and the step they are dead from.
  std::map<RobotId, Step> lost_since_;
  /// Restarted robots whose agent did not come back in time: not waited for.
  std::vector<bool> no_show_;
  /// Robots whose agent said it is ready (before step 0 of a lockstep start).
  std::vector<bool> ready_;
  /// Wall-clock mode: each robot's newest command and its step; the simulated link of the
  /// commands; the noise stream.
  std::vector<std::optional<std::pair<Step, VelocityCommand>>> newest_commands_;
  /// The step of each robot's command applied in the last period (0: none).
  std::vector<Step> applied_steps_;
  std::optional<LinkModel<dds::Received<swarm_dds::Command>>> command_link_;
  RandomStream noise_rng_;
};

}  // namespace swarm
