#pragma once
/// Runs a mission as separate processes, on this host or on the hosts of a manifest: one swarm_world (or, with robot
/// bridges, swarm_observe and N swarm_bridge_sim) and N swarm_agent children, their progress read from the world, the summary collected from its JSON.
/// Every child is stopped and the shared-memory files of dead participants removed at
/// the end, on failure and on interruption.
#include <sys/types.h>

#include <atomic>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/mission.hpp"

#include "deploy/inproc_driver.hpp"
#include "deploy/process.hpp"

namespace swarm {

struct LocalLaunchPlan {
  /// Folder holding swarm_world and swarm_agent (on this host).
  std::string bin_dir;
  /// Where each process runs (a host of the manifest, swarm_launch --hosts); unset:
  /// all on this host, from bin_dir.
  std::function<HostAccess(const Role&)> host_for;
  /// Mission arguments every child gets (--scenario, --robots, --seed, ...).
  std::vector<std::string> mission_args;
  int robots = 0;
  /// DDS domain of the run: locked for the run so two launches never share it.
  int domain = 0;
  /// Extra arguments for every child (e.g. --qos FILE, --log-level).
  std::vector<std::string> child_args;
  /// Extra arguments for the world only (e.g. --record FILE); a restarted world gets them too.
  std::vector<std::string> world_args;
  /// False: the agents run already (swarm_agent --await-mission, e.g. from systemd on
  /// robot computers) and take the mission the world publishes; none is started here.
  bool start_agents = true;
  /// Extra arguments for every agent (e.g. --world-timeout S).
  std::vector<std::string> agent_args;
  /// Polled about 10 times a second: robots whose agent to SIGKILL now (the live view's
  /// kill button). The world declares such a robot lost once its lease expires, as after
  /// a kill by hand, and the swarm takes over; it is not a failed run.
  std::function<std::vector<int>()> take_kill_requests;
  /// Whole-run limit (s); the run fails when it passes.
  double timeout_s = 1800.0;
  /// Scheduled failures: agent `robot` gets SIGKILL once the world reports step `step`
  /// (the world drops the robot at that step itself); its death is not a failed run.
  std::vector<FailureSpec> kills;
  /// Scheduled restarts of agents killed on schedule: agent `robot` is started again with
  /// --rejoin (RestartSpec; `step`: the step it is back from, MissionConfig::rejoin_step).
  std::vector<RestartSpec> restarts;
  /// SIGKILL the world once it reports this step, and start it again at once from its
  /// checkpoint (swarm_world --resume): the run goes on as if nothing happened.
  std::optional<Step> kill_world_at;
  /// When set, a folder where every child writes what its readers took per topic and
  /// its context switches at its end (--stats-json): world.json, agent_<i>.json, and
  /// agent_<i>_<pid>.json for an agent started again.
  std::string stats_dir;
  /// When set (wall clock), a folder where agent i writes its replica's trace as it grows
  /// (swarm_agent --replica-trace): agent_<i>.jsonl.
  std::string replica_trace_dir;
  /// No simulator: swarm_observe referees the run from the true poses, and each robot is
  /// a swarm_bridge_sim process beside its agent (wall-clock missions only).
  bool bridges = false;
  /// With bridges: SIGKILL robot `robot`'s swarm_bridge_sim once the observer reports
  /// `step` (the robot dies; its agent finds it lost and leaves, kExitRobotLost).
  std::vector<std::pair<int, Step>> bridge_kills;
  /// The commands of the mission's discovery servers (HostPlan::discovery_server_command),
  /// started first, on host_for(Role::discovery_server(i)). One that ends (a kill -9) is
  /// started again at once, and resumes from its backup.
  struct DiscoveryServerCommands {
    /// Its first start (a fresh backup).
    std::vector<std::string> start;
    /// A start after it ended (from its backup).
    std::vector<std::string> restart;
  };
  std::vector<DiscoveryServerCommands> discovery_servers;
  /// SIGKILL discovery server `index` once the world reports `step` (tests and benches).
  std::vector<std::pair<int, Step>> discovery_server_kills;
};

struct LocalLaunchResult {
  /// The world's summary JSON text, if the world wrote one.
  std::optional<std::string> summary_json;
  /// Empty on success, else what went wrong (a child crashed, timeout, interrupted).
  std::string failure;
  bool interrupted = false;
  int world_exit_code = -1;
  pid_t world_pid = -1;
  std::vector<pid_t> agent_pids;
  /// With LocalLaunchPlan::bridges: robot i's swarm_bridge_sim.
  std::vector<pid_t> bridge_pids;
  /// Robot -> when its agent got SIGKILL (s on the steady clock every process shares).
  std::map<int, double> killed_at_s;
  /// Robot -> when its swarm_bridge_sim got SIGKILL (LocalLaunchPlan::bridge_kills; same clock).
  std::map<int, double> bridge_killed_at_s;
  /// Robot -> pid of its restarted agent.
  std::map<int, pid_t> restarted_pids;
  /// Discovery server index -> steps at which it was found ended and started again.
  std::map<int, std::vector<Step>> discovery_server_restarts;
  /// Steps at which the world was killed and restarted from its checkpoint.
  std::vector<Step> world_restarts;
};

/// Runs the plan to its end. `interrupt` may be set from a signal handler.
LocalLaunchResult launch_local(const LocalLaunchPlan& plan, const ProgressFn& progress,
                               const std::atomic<bool>& interrupt);

}  // namespace swarm
