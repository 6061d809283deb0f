#pragma once
/// swarm_bridge: the robot's side of the seam between an agent and its robot
/// (docs/robot-bridge.md). A robot integrator's bridge publishes the robot's sensing on
/// its topic, takes the agent's velocity commands through a watchdog, and obeys the swarm's
/// e-stop; optionally it reports the robot's true pose (motion capture) for an observer.
/// One RobotBridge per robot process; it owns its DDS entities, its listeners only queue.
#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/messages.hpp"
#include "common/mission.hpp"
#include "deploy/bridge/command_watchdog.hpp"
#include "deploy/bridge/peer_track.hpp"
#include "idl/dds/convert.hpp"
#include "idl/dds/dds_node.hpp"
#include "swarmPubSubTypes.h"

namespace swarm::bridge {

/// What the bridge counted (logged at the end).
struct BridgeStats {
  std::int64_t sensing_written = 0;
  std::int64_t commands_taken = 0;
  /// Periods in which the watchdog held the robot still (no fresh command).
  std::int64_t watchdog_periods = 0;
  /// Of those, periods held because the newest command had been applied for the H periods
  /// the agent kept it clear for, though it was not yet older than the watchdog (a
  /// control loop that ran late and then caught up).
  std::int64_t overheld_periods = 0;
  std::int64_t estop_periods = 0;
  std::int64_t rejected_samples = 0;
};

class RobotBridge {
 public:
  using Clock = std::chrono::steady_clock;
  /// The bridge of robot `robot`: a participant (bridge_participant_id) on the mission's
  /// domain, the robot's sensing writer, the command, e-stop and (optional) truth readers.
  /// Commands older than `watchdog_s`, or applied for ClockSpec::hold_periods periods
  /// already, hold the robot still.
  /// @throws std::invalid_argument for a bad id, std::runtime_error if an entity fails.
  RobotBridge(const MissionConfig& mission, RobotId robot, double watchdog_s);
  RobotBridge(const RobotBridge&) = delete;
  RobotBridge& operator=(const RobotBridge&) = delete;

  /// Publishes what the robot senses now (`frame.step`: the bridge's own period count,
  /// increasing), with the robots it knows alive and the run's phase.
  void publish_sensing(const SensingFrame& frame, const std::vector<RobotId>& live, dds::Phase phase);
  /// The velocity to apply now (m per control period, mission frame): the agent's newest
  /// valid command, or zero if it is older than the watchdog, if it was returned for
  /// hold_periods calls already, if none came, or if the swarm is e-stopped. Call once
  /// per control period.
  Vec2 command_now();
  /// The swarm's e-stop holds (the latest e-stop sample said stop).
  bool estopped();
  /// Reports the robot's true pose (motion capture; swarm_bridge_sim's own state), which
  /// it holds `ahead_s` after now: the sample's source timestamp says when (the observer
  /// checks contacts at instants of that clock).
  void publish_truth(Step step, const Pose2& pose, double ahead_s = 0.0);
  /// Another robot's reported track (deploy/bridge/peer_track.hpp) and when its newest
  /// pose came (steady clock).
  struct PeerTruth {
    PeerTrack track;
    Clock::time_point came;
  };
  const std::map<RobotId, PeerTruth>& peer_truths();
  /// Readers matched with this robot's truth writer: the observer's, the other bridges'
  /// and this bridge's own (a participant's reader matches its own writers).
  int truth_readers() const;
  /// The phase of the observer's latest tick (running if none came yet).
  dds::Phase run_phase();
  const BridgeStats& stats() const { return stats_; }

 private:
  void drain();

  MissionConfig mission_;
  RobotId robot_;
  CommandWatchdog watchdog_;
  dds::SampleLimits limits_;
  dds::Waker waker_;
  dds::Inbox<swarm_dds::Command> commands_;
  dds::Inbox<swarm_dds::EStop> estops_;
  dds::Inbox<swarm_dds::RobotTruth> truths_;
  dds::Inbox<swarm_dds::Tick> ticks_;
  dds::Participant participant_;
  eprosima::fastdds::dds::DataWriter* sensing_writer_ = nullptr;
  eprosima::fastdds::dds::DataWriter* truth_writer_ = nullptr;
  /// Only robot i's agent speaks for robot i on the command topic.
  dds::WriterBinding command_binding_;
  /// The step of the command command_now() returned last (0: it returned zero).
  Step applied_step_ = 0;
  bool estop_ = false;
  /// Why the watchdog holds the robot still now (logged when that changes), kNone if it
  /// does not.
  CommandWatchdog::Hold holding_ = CommandWatchdog::Hold::kNone;
  std::map<RobotId, PeerTruth> peers_;
  dds::Phase phase_ = dds::Phase::kRunning;
  BridgeStats stats_;
};

}  // namespace swarm::bridge
