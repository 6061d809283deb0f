#pragma once
/// One robot's DDS node: a thin lockstep wrapper around AgentCore. It reads its own
/// sensing topic, exchanges coverage deltas with its peers on exchange steps (and initial
/// states at step 0), and writes one command per step. Listener callbacks only queue
/// samples; everything else runs on the thread that calls run().
#include <atomic>
#include <map>
#include <set>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "agent/core/agent_core.hpp"
#include "agent/deferred_samples.hpp"
#include "agent/replica_trace.hpp"
#include "common/link_model.hpp"
#include "common/mission.hpp"
#include "idl/dds/convert.hpp"
#include "idl/dds/dds_node.hpp"
#include "idl/dds/static_discovery.hpp"
#include "swarmPubSubTypes.h"

namespace swarm {

struct AgentNodeOptions {
  /// Give up if no sensing arrives for this long (s): the world is gone.
  double world_timeout_s = 120.0;
  /// This process takes over a robot declared dead (killed or stopped, on a schedule or
  /// not): at its scheduled return (MissionConfig::rejoins), else when the world takes it
  /// back on request, it takes the shared state from a peer's snapshot and carries on.
  bool rejoin = false;
  /// Wall clock: write the replica's covered cells here whenever they grow (ReplicaTrace).
  std::string replica_trace;
};

/// Counters of one agent's run, logged at the end.
struct AgentNodeStats {
  Step last_step = 0;
  std::int64_t rejected_samples = 0;
  /// The world declared this robot dead (a scheduled stop) before the run ended.
  bool declared_dead = false;
  /// Wall clock: the robot's sensing went silent for clock.robot_lost_after_s; the agent
  /// left the swarm.
  bool robot_lost = false;
  std::int64_t peer_wait_timeouts = 0;
  bool world_finished = false;
  /// The world ended the run (finished or aborted) before this agent stopped.
  bool run_ended = false;
  /// Samples this agent's readers took, per topic.
  dds::TakenByTopic samples_taken;
  /// Their CDR bytes, for the data topics (sensing, coverage).
  dds::TakenByTopic bytes_taken;
  /// Lockstep, from step 0 to the end of the run: what the steps cost this process, and
  /// the samples its readers took meanwhile (dds::steps_usage; "steps_samples_taken").
  std::map<std::string, double> steps_usage;
  /// Wall-clock mode: control periods, those in which the newest sensing was stale (the
  /// agent commanded zero), those that began late (the previous one overran), samples the
  /// simulated link dropped (LinkSpec), and the deltas written.
  std::int64_t periods = 0;
  std::int64_t stale_periods = 0;
  std::int64_t late_periods = 0;
  std::int64_t link_dropped = 0;
  std::int64_t deltas_written = 0;
  std::int64_t estop_periods = 0;
};

class AgentNode {
 public:
  /// @throws std::invalid_argument for a bad id, std::runtime_error if an entity fails.
  AgentNode(const MissionConfig& mission, RobotId id, AgentNodeOptions options);
  ~AgentNode();
  AgentNode(const AgentNode&) = delete;
  AgentNode& operator=(const AgentNode&) = delete;

  /// Runs until the world ends the mission or stop() is called: in lockstep, or on the
  /// wall clock (clock { mode: WALL }, run_wall).
  /// @throws std::runtime_error if the world goes silent for world_timeout_s.
  AgentNodeStats run();
  /// Asks run() to return (thread- and signal-safe).
  void stop() { stop_requested_ = true; }

 private:
  using Clock = std::chrono::steady_clock;

  /// The next sensing frame after `after` (or of step 0 first).
  std::optional<swarm_dds::Sensing> wait_sensing(std::optional<Step> after);
  /// Queues the world's frames (from its writer only) in pending_sensing_, and when they
  /// came (steady clock, s) in `arrived_s` if given.
  void drain_sensing(std::vector<double>* arrived_s = nullptr);
  /// True if a queued frame after step `k` no longer lists `peer` as live: the world
  /// declared it gone meanwhile, and this agent must not wait for it at step `k`.
  bool dropped_since(Step k, RobotId peer) const;
  /// True if a queued frame after step `k` is the world's notice that this robot was
  /// declared dead (it was stopped meanwhile): it must not wait for any peer at step `k`.
  bool declared_dead_after(Step k) const;
  /// True once peers' samples have waited beyond sample_horizon() for kLeftBehindFor with
  /// no newer frame: the world went on without this robot (it was declared dead while
  /// stopped, and the notice did not come).
  bool left_behind();
  static constexpr std::chrono::seconds kLeftBehindFor{3};
  void drain_peers();
  /// Rejects (and counts) a claim of `robot` for `step` made after the world declared it
  /// dead: it comes from an old incarnation. @returns true if rejected.
  bool stale_claim(const char* topic, RobotId robot, Step step);
  /// Validates every queued sample of `inbox`; counts and logs the bad ones (invalid, of
  /// a robot from a writer not its own (`binding`), or from more than two exchanges in
  /// the future), hands the good ones (as core structs) to `handle`.
  /// Samples more than two exchanges ahead wait in `deferred` until this agent catches up.
  /// The latest step a peer's sample may be of now; later ones wait (drain_valid).
  Step sample_horizon() const;
  /// Hands the `deferred` samples that are no longer beyond sample_horizon() to `handle`.
  template <class Value, class Handle>
  void replay_deferred(DeferredSamples<Value>& deferred, const char* topic, Handle handle);
  template <class Sample, class Value, class Handle>
  void drain_valid(dds::Inbox<Sample>& inbox, DeferredSamples<Value>& deferred, dds::WriterBinding& binding,
                   const char* topic, Handle handle);
  /// drain_valid of samples taken already (`received`); with no `binding` (the relayed
  /// deltas: the world vouched for their writers) the writer is not checked.
  template <class Sample, class Value, class Handle>
  void take_valid(std::vector<dds::Received<Sample>> received, DeferredSamples<Value>& deferred,
                  dds::WriterBinding* binding, const char* topic, Handle handle);
  /// Lockstep.coverage_relay: the deltas of the world's bundles (from the world's writer
  /// only), and the latest bundle's step in relay_step_.
  std::vector<dds::Received<swarm_dds::Coverage>> drain_relay();
  /// Rejects (and counts) the samples that still wait (at the end of the run).
  void reject_deferred();
  /// Samples rejected so far, the undecodable payloads included.
  std::uint64_t rejected_so_far() const;
  /// Counts and logs a rejected sample.
  void reject(const char* topic, const std::string& why);
  /// Blocks until every peer endpoint and the world's command reader are matched, then
  /// tells the world this agent is ready (dds::ready_announcement).
  /// @throws std::runtime_error on the discovery timeout or a failed write.
  void wait_for_peers_matched();
  /// Writes this agent's ready announcement (again); ready_announced_at_ says when.
  /// @throws std::runtime_error if the write fails.
  void announce_ready();
  /// Waits until `missing()` (the number of live peers whose samples have not come yet)
  /// is 0, draining peer samples, at most `timeout_s`. @returns false on timeout.
  template <class Missing>
  bool wait_peers(Missing missing, double timeout_s);
  void assert_liveliness_loop();
  /// Starts assert_liveliness_loop on its own thread, once.
  void start_liveliness();
  /// Exchange step `k`: writes the own delta (full counters when a missed peer is back),
  /// waits for every live peer's, and notes the peers it went on without.
  void exchange(Step k, const std::vector<RobotId>& live);
  /// After deciding step `k`: if a restarted robot is back at k + 1 and this agent is the
  /// lowest live one, it writes that robot its snapshot of the replica.
  void hand_over_snapshots(Step k, const std::vector<RobotId>& live, const std::vector<RobotId>& joining);
  /// A new process for a robot declared dead and not scheduled to return: finds the
  /// notice of its death among the world's last frames and asks the world to take the
  /// robot back (robot_state of that step) until it answers with a kAdmitted frame.
  /// @returns the step it is back from, or none if the world did not answer in time.
  std::optional<Step> ask_to_return();
  /// A robot back at step `back` (restarted, or stopped and gone on): waits for its
  /// snapshot, restores it, and announces that it
  /// is ready (robot_state of the step it is back from).
  /// @returns the step of the snapshot (the last one before it is back)
  /// @throws std::runtime_error if no valid snapshot came within world_timeout_s.
  Step rejoin(Step back);
  /// Restores the first valid snapshot for this robot of step `after` among the queued
  /// ones; counts and logs the bad ones. @returns true once restored.
  bool restore_from_inbox(Step after);

  AgentNodeStats run_lockstep();
  /// The wall-clock loop (agent/agent_node_wall.cpp): every control period it acts on the
  /// newest sensing, merges whatever came from its peers, writes its delta every
  /// exchange_period periods, and never waits for anyone.
  AgentNodeStats run_wall();
  /// Wall-clock mode: takes the newest valid sensing frame (through the simulated link)
  /// into newest_sensing_. @returns the phase of the world's frames if it ended the run.
  void take_newest_sensing();
  /// Wall-clock mode: peers' starts (take_in), deltas and targets, through the link.
  void drain_peers_wall();
  /// Wall-clock mode: the robots alive now by their leases (self, and peers whose start
  /// is known and whose robot_state lease runs).
  std::vector<RobotId> live_by_lease() const;
  /// Writes a command for step `k` (checked write; zero velocity when `command` is none).
  void write_command(Step k, const VelocityCommand& command);

  MissionConfig mission_;
  RobotId self_;
  AgentNodeOptions options_;
  AgentCore core_;
  dds::SampleLimits limits_;
  // The listeners outlive the participant (declared before it, destroyed after it): a
  // Fast DDS thread may be inside a callback until the readers are deleted.
  dds::Waker waker_;
  dds::Inbox<swarm_dds::Sensing> sensing_inbox_;
  dds::Inbox<swarm_dds::RobotState> state_inbox_;
  dds::Inbox<swarm_dds::Coverage> coverage_inbox_;
  /// Lockstep.coverage_relay: the world's bundles of every robot's deltas, instead of
  /// coverage_inbox_.
  dds::Inbox<swarm_dds::CoverageBundle> relay_inbox_;
  dds::Inbox<swarm_dds::TargetReport> targets_inbox_;
  dds::Inbox<swarm_dds::Snapshot> snapshot_inbox_;
  /// Wall-clock mode: the robot_state listener (starts and leases of the peers), and the
  /// swarm's e-stop (while it holds, the agent commands zero and does not decide, so it
  /// takes the stop for no motor failure).
  dds::LivelinessWatch peer_watch_;
  dds::Inbox<swarm_dds::EStop> estop_inbox_;
  bool estop_ = false;
  /// Static endpoint discovery's plan (empty without --static-discovery): before
  /// participant_, which is made with it.
  dds::EndpointPlan endpoint_plan_;
  /// Before participant_: it hears of that participant's discoveries until it is gone.
  dds::ParticipantRoster roster_;
  dds::Participant participant_;
  eprosima::fastdds::dds::DataReader* sensing_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* state_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* coverage_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* targets_reader_ = nullptr;
  eprosima::fastdds::dds::DataWriter* targets_writer_ = nullptr;
  eprosima::fastdds::dds::DataWriter* command_writer_ = nullptr;
  eprosima::fastdds::dds::DataWriter* state_writer_ = nullptr;
  eprosima::fastdds::dds::DataWriter* coverage_writer_ = nullptr;
  eprosima::fastdds::dds::DataReader* snapshot_reader_ = nullptr;
  eprosima::fastdds::dds::DataWriter* snapshot_writer_ = nullptr;
  /// Which writer speaks for which robot, per topic (sensing: the world's, for self).
  dds::WriterBinding sensing_binding_;
  dds::WriterBinding state_binding_, coverage_binding_, targets_binding_, snapshot_binding_;
  dds::WriterBinding relay_binding_;
  /// The step of the latest bundle relayed by the world (Lockstep.coverage_relay).
  std::optional<Step> relay_step_;
  std::vector<swarm_dds::Sensing> pending_sensing_;
  std::map<RobotId, PeerState> initial_states_;
  /// Step of the latest coverage delta merged from each peer.
  std::map<RobotId, Step> peer_delta_step_;
  /// Peers this agent went on without at an exchange (peer_timeout_ms); once one of them
  /// is heard from again, this agent sends its full counters at the next exchange.
  std::set<RobotId> missed_peers_;
  /// Peers' samples beyond sample_horizon(), per topic, until this agent catches up.
  DeferredSamples<PeerState> deferred_states_;
  DeferredSamples<TargetReport> deferred_targets_;
  DeferredSamples<CoverageDelta> deferred_deltas_;
  bool resync_due_ = false;
  /// Wall-clock mode: the newest sensing frame and when it came (steady clock); the
  /// simulated link of sensing and of the peers' deltas; the robots live last period.
  /// When the ready announcement was last written, until the first sensing came
  /// (dds::kReadyRepeatPeriod).
  std::optional<Clock::time_point> ready_announced_at_;
  /// Since when peers' samples wait beyond the horizon with no newer frame (left_behind).
  std::optional<Clock::time_point> behind_since_;
  std::optional<swarm_dds::Sensing> newest_sensing_;
  /// Frames that came before the newest since the last period (observed before it).
  std::vector<swarm_dds::Sensing> passed_sensing_;
  Clock::time_point newest_sensing_at_{};
  std::optional<LinkModel<swarm_dds::Sensing>> sensing_link_;
  std::optional<LinkModel<CoverageDelta>> delta_link_;
  std::vector<RobotId> live_last_;
  /// The counts of the last delta written (each change goes out twice).
  std::vector<std::pair<CellIndex, std::uint16_t>> previous_delta_counts_;
  std::optional<ReplicaTrace> replica_trace_;

  AgentNodeStats stats_;
  std::atomic<bool> stop_requested_{false};
  std::atomic<bool> liveliness_running_{true};
  std::thread liveliness_thread_;
};

}  // namespace swarm
