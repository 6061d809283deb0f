// swarm_launch: runs a mission (world + N agent processes over DDS, or --inproc in one
// process) and prints its summary.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>
#include <utility>

#include "agent/core/swarm_frame.hpp"
#include "common/exit_codes.hpp"
#include "common/participant_ids.hpp"
#include "common/topic_names.hpp"
#include "deploy/host_plan.hpp"
#include "deploy/inproc_driver.hpp"
#include "deploy/local_launcher.hpp"
#include "deploy/mission_security.hpp"
#include "deploy/progress.hpp"
#include "deploy/view/view_server.hpp"
#include "idl/dds/security.hpp"
#include "idl/proto/host_manifest_loader.hpp"
#include "idl/proto/mission_options.hpp"
#include "world/run_recorder.hpp"

namespace {

std::atomic<bool> g_interrupted{false};  // only for the signal handler

void on_signal(int) { g_interrupted = true; }

/// Folder of this executable (swarm_world and swarm_agent are built beside it).
std::string own_dir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : exe.parent_path().string();
}

/// Kills asked for by the live view's page (its HTTP threads), taken by the launcher's loop.
class KillRequests {
 public:
  explicit KillRequests(int robots) : robots_(robots) {}
  std::string ask(int id) {
    if (id < 0 || id >= robots_) {
      return "no robot " + std::to_string(id) + " in this mission (ids 0.." + std::to_string(robots_ - 1) + ")";
    }
    std::lock_guard lock(mutex_);
    pending_.push_back(id);
    return "killing robot " + std::to_string(id) +
           "'s agent (SIGKILL, if its process still runs): the world "
           "declares it lost once its lease expires (about 1 s), and the others take over";
  }
  std::vector<int> take() {
    std::lock_guard lock(mutex_);
    return std::exchange(pending_, {});
  }

 private:
  int robots_;
  std::mutex mutex_;
  std::vector<int> pending_;
};

/// The live view of --view, serving `record` as the run writes it; its kill button goes
/// to `kills` (none: no button). @throws std::runtime_error if the port cannot be bound.
std::unique_ptr<swarm::ViewServer> start_view(const std::string& host, int port, const std::string& record,
                                              KillRequests* kills) {
  std::filesystem::remove(record);  // a file of an earlier run is not this run
  swarm::ViewOptions options;
  options.host = host;
  options.port = port;
  options.recording_path = record;
  if (kills) options.kill = [kills](int id) { return kills->ask(id); };
  auto view = std::make_unique<swarm::ViewServer>(options);
  std::cerr << "live view: " << view->url() << std::endl;
  return view;
}

/// After the run: keeps the live view up `seconds` (or until Ctrl-C).
void linger(const swarm::ViewServer& view, double seconds) {
  std::cerr << "live view: the run ended; it stays at " << view.url() << " for " << seconds << " s" << std::endl;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until && !g_interrupted) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

/// What gather_process_stats made of the children's files.
struct GatheredStats {
  bool written = false;
  /// Files that are not valid JSON (a process stopped while it wrote them), left out.
  std::vector<std::string> unreadable;
};

/// Gathers the children's --stats-json files of `dir` into one JSON file at `out`:
/// {"processes": [...], "unreadable": [file names]}, sorted by process name.
GatheredStats gather_process_stats(const std::string& dir, const std::string& out_path) {
  GatheredStats gathered;
  std::vector<nlohmann::json> processes;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    std::ifstream in(entry.path());
    try {
      processes.push_back(nlohmann::json::parse(in));
    } catch (const nlohmann::json::exception& e) {
      spdlog::warn("--process-stats: {} is not valid JSON, left out: {}", entry.path().filename().string(), e.what());
      gathered.unreadable.push_back(entry.path().filename().string());
    }
  }
  std::sort(processes.begin(), processes.end(), [](const nlohmann::json& a, const nlohmann::json& b) {
    return a.value("process", "") < b.value("process", "");
  });
  std::sort(gathered.unreadable.begin(), gathered.unreadable.end());
  std::ofstream out(out_path);
  out << nlohmann::json{{"processes", processes}, {"unreadable", gathered.unreadable}}.dump(1) << '\n';
  gathered.written = static_cast<bool>(out);
  if (!gathered.written) spdlog::error("cannot write the process statistics to {}", out_path);
  return gathered;
}

/// How long a host has to answer the check before the run (ssh connects first).
constexpr double kHostCheckTimeoutS = 15.0;

/// Where the processes run and how they find each other.
/// @throws swarm::ScenarioError (manifest) or std::invalid_argument (profile).
swarm::HostPlan make_host_plan(const std::string& hosts_file, const std::string& discovery_name,
                               const std::string& bin_dir, const swarm::MissionConfig& mission, bool bridges) {
  std::optional<swarm::DiscoveryProfile> discovery;
  if (!discovery_name.empty()) discovery = swarm::discovery_profile_from(discovery_name);
  const int robots = mission.robots.count;
  const int domain = mission.lockstep.domain_id;
  if (const std::string why = swarm::participant_ports_problem(domain, swarm::highest_participant_id(robots, bridges));
      !why.empty()) {
    throw std::invalid_argument(why);
  }
  if (!hosts_file.empty()) {
    const swarm::HostManifest manifest = swarm::load_host_manifest(hosts_file, robots);
    return swarm::HostPlan::from_manifest(manifest, bin_dir, discovery, robots, bridges, domain);
  }
  // Loopback at every size: on one host simple discovery (with the lease of
  // common/discovery_timing.hpp) settled sooner than Fast DDS 2.9.1's discovery server at
  // 30, 60, 100 and 200 agents (docs/hosts.md, "Scale on one host").
  if (!discovery) discovery = swarm::DiscoveryProfile::kLoopback;

  return swarm::HostPlan::local(bin_dir, *discovery, domain);
}

/// scripts/keystore: installed as swarm_keystore beside swarm_launch, else the source tree's.
std::string keystore_tool() {
  const std::string installed = own_dir() + "/swarm_keystore";
  return std::filesystem::exists(installed) ? installed : std::string(SWARM_KEYSTORE_TOOL);
}

/// What --security CHOICE asks of MissionKeystore: a keystore for every process this
/// launcher starts. @throws std::invalid_argument saying what does not fit with it.
swarm::MissionSecurityRequest security_request(const std::string& choice, const swarm::MissionConfig& mission,
                                               bool inproc, bool static_endpoints,
                                               const std::optional<swarm::HostPlan>& host_plan, bool bridges,
                                               bool await_agents) {
  if (inproc) throw std::invalid_argument("--security: an --inproc run has no DDS to secure");
  swarm::dds::check_security_fits(static_endpoints,
                                  host_plan ? host_plan->discovery() : swarm::DiscoveryProfile::kLoopback);
  swarm::MissionSecurityRequest request;
  request.choice = choice;
  request.robots = mission.robots.count;
  request.domain = mission.lockstep.domain_id;
  request.participants = swarm::launched_enclaves(mission.robots.count, bridges, !await_agents);
  // The world vouches for the deltas it relays: it is the lockstep's simulator, which
  // already decides what every robot senses (docs/security.md, "The relayed deltas").
  if (mission.lockstep.coverage_relay) {
    request.must_publish[swarm::kWorldParticipantName] = {swarm::dds::kCoverageRelayTopic};
  }
  request.keystore_tool = keystore_tool();
  return request;
}

/// deploy/qos/discovery_server.xml, the profile of the discovery servers (its text is
/// handed to each server's host with the command).
std::string discovery_server_profile() {
  // Installed: <prefix>/share/swarm-bc/qos beside <prefix>/bin; else the source tree's.
  std::string path = own_dir() + "/../share/swarm-bc/qos/discovery_server.xml";
  if (!std::filesystem::exists(path)) path = SWARM_QOS_DIR "/discovery_server.xml";
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in || text.str().empty()) throw std::runtime_error("cannot read " + path);
  return text.str();
}

/// Everything the command line sets (add_options).
struct LaunchOptions {
  swarm::MissionOptions mission_options;
  std::string summary_json;
  std::string processes_json;
  std::string bin_dir = own_dir();
  std::string qos_file;
  std::string log_level = "warn";
  double timeout_s = 1800.0;
  bool inproc = false;
  bool quiet = false;
  std::optional<swarm::Step> kill_world_at;
  std::string record;
  swarm::Step record_every = 1;
  bool live_view = false;
  int view_port = 8765;
  std::string view_host = "127.0.0.1";
  double view_linger_s = 2.0;
  int step_period_ms = -1;
  bool bridges = false;
  std::vector<std::string> kill_bridges;
  std::string hosts_file;
  std::string discovery_name;
  std::string static_discovery = "auto";
  bool await_agents = false;
  std::string mission_version;
  double discovery_timeout_s = 0.0;
  std::vector<std::string> kill_servers;
  std::string process_stats;
  std::string replica_trace_dir;
  std::string security_choice;
};

/// The command line of swarm_launch into `o`.
void add_options(CLI::App& app, LaunchOptions& o) {
  o.mission_options.add_to(app);
  app.add_flag("--bridges", o.bridges,
               "no simulator: each robot is a swarm_bridge_sim process (a simulated differential-drive robot "
               "behind the robot seam, docs/robot-bridge.md) beside its agent, and swarm_observe computes coverage "
               "from their true poses; needs --clock wall");
  app.add_option("--kill-bridge", o.kill_bridges,
                 "with --bridges: SIGKILL robot ID's swarm_bridge_sim at STEP (ID@STEP, repeatable): the robot dies, "
                 "its agent finds it lost after clock.robot_lost_after_s and leaves, and the others take over");
  app.add_option(
         "--hosts", o.hosts_file,
         "host manifest (deploy/hosts/*.pbtxt): which host runs the world and which robots, how each is reached "
         "(ssh or a command prefix) and how they find each other; every host is checked before anything "
         "starts")
      ->check(CLI::ExistingFile);
  app.add_option("--discovery", o.discovery_name,
                 "loopback, lan or discovery-server (default: the manifest's; without --hosts loopback)")
      ->check(CLI::IsMember({"loopback", "lan", "discovery-server"}));
  app.add_option("--static-discovery", o.static_discovery,
                 "lockstep world and agents take each other's endpoints from the mission's plan instead of Fast DDS's "
                 "endpoint discovery: on, off, or auto (on for a mission on this host past participant id 119, "
                 "where endpoint discovery does not settle on 2 cores)")
      ->check(CLI::IsMember({"auto", "on", "off"}));
  app.add_flag("--await-agents", o.await_agents,
               "start no agent: they run already (swarm_agent --id I --await-mission, e.g. a systemd unit on each "
               "robot computer, deploy/systemd) and take the mission the world publishes by DDS");
  app.add_option("--mission-version", o.mission_version,
                 "with --await-agents: the build the published mission says it is for (default: this one; for "
                 "testing that agents refuse a mission of another build)");
  app.add_option("--discovery-timeout", o.discovery_timeout_s,
                 "seconds the world waits for every agent to be discovered (default: 60, or 1.5 per agent past 40); "
                 "the agents wait twice as long for the world")
      ->check(CLI::PositiveNumber);
  app.add_option("--kill-discovery-server", o.kill_servers,
                 "SIGKILL discovery server I at STEP (I@STEP, repeatable): the launcher starts it again from its "
                 "backup and the run goes on");
  app.add_option("--summary-json", o.summary_json, "write the run summary as JSON to this file");
  app.add_option("--processes-json", o.processes_json, "write the PIDs of the world and agent processes to this file");
  app.add_option("--process-stats", o.process_stats,
                 "write, per process of the mission, the samples its readers took per topic and its context "
                 "switches and CPU time (JSON; not with --inproc)");
  app.add_option("--replica-trace", o.replica_trace_dir,
                 "wall clock: each agent writes its coverage replica here as it grows (agent_<i>.jsonl; scripts/bench "
                 "wall measures from them how far the replicas differ)")
      ->check(CLI::ExistingDirectory);
  app.add_option("--security", o.security_choice,
                 "DDS-Security (docs/security.md): a keystore made by scripts/keystore, or auto for a fresh one made "
                 "for this mission and removed after it; every enclave is checked before anything starts");
  app.add_flag("--inproc", o.inproc, "run agents and world in this process, without DDS (same result)");
  app.add_option("--bin-dir", o.bin_dir, "folder of swarm_world and swarm_agent (default: beside swarm_launch)")
      ->check(CLI::ExistingDirectory);
  app.add_option("--qos", o.qos_file, "Fast DDS XML profiles for every child")->check(CLI::ExistingFile);
  app.add_option("--timeout", o.timeout_s, "fail the run after this many seconds")->check(CLI::PositiveNumber);
  app.add_option("--log-level", o.log_level, "log level of the children: trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  app.add_flag("-q,--quiet", o.quiet, "no progress bar");
  app.add_option("--kill-world", o.kill_world_at,
                 "SIGKILL the world at STEP and restart it from its checkpoint (swarm_world --resume); with "
                 "--inproc nothing happens (the run is the same)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--record", o.record,
                 "record the run to this file as it goes (poses, modes, visits, events, summary; swarm_render "
                 "draws it)");
  app.add_option("--record-every", o.record_every, "a step frame of the recording every this many steps")
      ->check(CLI::Range(swarm::Step{1}, swarm::Step{100000}));
  app.add_flag("--view", o.live_view,
               "serve a live view of the run (a web page: field, robots, coverage, a kill button) at "
               "http://127.0.0.1:8765/; the steps are paced (--step-period-ms, default 20 with --view)");
  app.add_option("--view-port", o.view_port, "port of the live view (0: any free one, printed)")
      ->check(CLI::Range(0, 65535));
  app.add_option("--view-host", o.view_host, "address the live view listens on (default loopback only)");
  app.add_option("--view-linger", o.view_linger_s, "seconds the live view stays up after the run ends")
      ->check(CLI::Range(0.0, 86400.0));
  app.add_option("--step-period-ms", o.step_period_ms,
                 "start a world step at most every this many ms (wall-clock pacing to watch a run; the results do "
                 "not change); default 0, or 20 with --view")
      ->check(CLI::Range(0, 60000));
}

/// A combination of options (and scenario) that cannot run, said on stderr.
/// @returns the exit code, or nothing when they fit
std::optional<int> refused_combination(const LaunchOptions& o, const swarm::MissionConfig& mission) {
  if (o.inproc && mission.clock.wall()) {
    spdlog::error(
        "--inproc: the wall-clock mode (clock {{ mode: WALL }}, --clock wall) runs processes on their own "
        "clocks; run it without --inproc");
    return swarm::kExitBadInput;
  }
  if (o.bridges && (!mission.clock.wall() || o.inproc || o.live_view || !o.record.empty() || o.kill_world_at ||
                    !o.process_stats.empty())) {
    spdlog::error(
        "--bridges: runs on the wall clock (--clock wall), without --inproc, --view, --record, "
        "--kill-world and --process-stats (there is no world process)");
    return swarm::kExitBadInput;
  }
  if (!o.replica_trace_dir.empty() && (!mission.clock.wall() || o.inproc)) {
    spdlog::error(
        "--replica-trace: for wall-clock runs of processes (--clock wall, without --inproc); lockstep "
        "replicas agree at every exchange step");
    return swarm::kExitBadInput;
  }
  const bool kills_agents = std::any_of(mission.failures.begin(), mission.failures.end(),
                                        [](const swarm::FailureSpec& f) { return f.declares_dead(); });
  if (o.await_agents && (o.inproc || o.bridges || kills_agents || !mission.restarts.empty() || o.live_view)) {
    spdlog::error(
        "--await-agents: the agents run already and are not this launcher's to kill or restart: no "
        "--inproc, --bridges, --kill, --stop, --restart or --view");
    return swarm::kExitBadInput;
  }
  if (!o.mission_version.empty() && !o.await_agents) {
    spdlog::error("--mission-version is for --await-agents");
    return swarm::kExitBadInput;
  }
  if (!o.kill_bridges.empty() && !o.bridges) {
    spdlog::error("--kill-bridge: there are bridges to kill only with --bridges");
    return swarm::kExitBadInput;
  }
  for (const auto& spec : o.kill_bridges) {
    try {
      const auto [robot, step] = swarm::robot_at_step("--kill-bridge", spec);
      if (robot >= mission.robots.count) {
        spdlog::error("--kill-bridge {}: robot {} out of range (the mission has {} robots)", spec, robot,
                      mission.robots.count);
        return swarm::kExitBadInput;
      }
    } catch (const swarm::ScenarioError& e) {
      spdlog::error("{}", e.what());
      return swarm::kExitBadInput;
    }
  }
  if (o.inproc && !o.process_stats.empty()) {
    spdlog::error("--process-stats: an --inproc run has no processes to count");
    return swarm::kExitBadInput;
  }
  return std::nullopt;
}

/// A --kill-discovery-server (or another option) that does not fit the run.
struct BadOption : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

/// What launch_local starts for this mission: the children, their arguments and where they
/// run. `keystore`: the enclaves every child is given (none: no security, or each host
/// has its own copy); `kill_requests`: the live view's kills (none: no view).
/// @throws BadOption for a --kill-discovery-server of a server the run does not have
swarm::LocalLaunchPlan local_plan(const LaunchOptions& o, const swarm::MissionConfig& mission,
                                  const swarm::HostPlan& host_plan, bool static_endpoints,
                                  const swarm::MissionKeystore* keystore, KillRequests* kill_requests) {
  swarm::LocalLaunchPlan plan;
  plan.bin_dir = o.bin_dir;
  plan.mission_args = o.mission_options.to_args();
  plan.robots = mission.robots.count;
  plan.domain = mission.lockstep.domain_id;
  plan.timeout_s = o.timeout_s;
  plan.kills = mission.failures;
  for (const auto& r : mission.restarts)
    plan.restarts.push_back(swarm::RestartSpec{r.robot, static_cast<int>(mission.rejoin_step(r))});
  plan.kill_world_at = o.kill_world_at;
  plan.bridges = o.bridges;
  for (const auto& spec : o.kill_bridges) plan.bridge_kills.push_back(swarm::robot_at_step("--kill-bridge", spec));
  plan.replica_trace_dir = o.replica_trace_dir;
  plan.host_for = [&host_plan](const swarm::Role& role) { return host_plan.host_for(role); };
  for (const auto& server : host_plan.discovery_servers()) {
    const std::string profile = discovery_server_profile();
    plan.discovery_servers.push_back({host_plan.discovery_server_command(server.index, profile, true),
                                      host_plan.discovery_server_command(server.index, profile, false)});
  }
  for (const auto& spec : o.kill_servers) {
    const auto kill = swarm::robot_at_step("--kill-discovery-server", spec);
    if (kill.first >= static_cast<int>(plan.discovery_servers.size())) {
      throw BadOption("--kill-discovery-server " + spec + ": the run has " +
                      std::to_string(plan.discovery_servers.size()) + " discovery server(s) (discovery " +
                      swarm::to_string(host_plan.discovery()) + ")");
    }
    plan.discovery_server_kills.push_back(kill);
  }
  plan.child_args = {"--log-level", o.log_level};
  if (!o.record.empty()) {
    plan.world_args = {"--record", o.record, "--record-every", std::to_string(o.record_every)};
  }
  if (o.await_agents) {
    plan.start_agents = false;
    plan.world_args.push_back("--publish-mission");
    if (!o.mission_version.empty())
      plan.world_args.insert(plan.world_args.end(), {"--mission-version", o.mission_version});
  }
  const double discovery_timeout_s =
      o.discovery_timeout_s > 0.0 ? o.discovery_timeout_s : std::max(60.0, 1.5 * mission.robots.count);
  plan.world_args.insert(plan.world_args.end(), {"--discovery-timeout", swarm::number_text(discovery_timeout_s)});
  plan.agent_args = {"--world-timeout", swarm::number_text(std::max(120.0, 2.0 * discovery_timeout_s))};
  if (o.step_period_ms > 0)
    plan.world_args.insert(plan.world_args.end(), {"--step-period-ms", std::to_string(o.step_period_ms)});
  if (kill_requests) plan.take_kill_requests = [kill_requests] { return kill_requests->take(); };
  if (!o.qos_file.empty()) plan.child_args.insert(plan.child_args.end(), {"--qos", o.qos_file});
  if (keystore) plan.child_args.insert(plan.child_args.end(), {"--security", keystore->dir()});
  if (static_endpoints) {
    plan.child_args.push_back("--static-discovery");
    spdlog::info("DDS: static endpoint discovery (the world and agents know each other's endpoints)");
  }
  return plan;
}

/// Runs the mission's processes as `plan` says and reads their summary into `summary`,
/// with the detection latencies of the kills this launcher made.
/// @returns the exit code of a run that failed (or of statistics that could not be
/// gathered), or nothing
std::optional<int> run_processes(swarm::LocalLaunchPlan plan, const LaunchOptions& o, const swarm::ProgressFn& progress,
                                 swarm::ProgressBar& bar, swarm::RunSummary& summary) {
  std::optional<swarm::TemporaryRecording> stats_dir;  // a fresh folder, removed at the end
  if (!o.process_stats.empty()) {
    stats_dir.emplace("swarm_launch_stats_");
    plan.stats_dir = stats_dir->dir();
  }
  const auto result = swarm::launch_local(plan, progress, g_interrupted);
  // Gathered after a failed run too (what each process had counted), without hiding
  // the failure; after a run that went well, a missing count is an error.
  if (stats_dir) {
    const GatheredStats gathered = gather_process_stats(stats_dir->dir(), o.process_stats);
    if (result.failure.empty() && (!gathered.written || !gathered.unreadable.empty())) {
      if (!gathered.unreadable.empty()) {
        spdlog::error("--process-stats: {} of the processes' statistics could not be read", gathered.unreadable.size());
      }
      return swarm::kExitError;
    }
  }
  bar.finish();
  if (!result.failure.empty()) {
    spdlog::error("run failed: {}", result.failure);
    return result.interrupted ? swarm::kExitInterrupted : swarm::kExitRunFailed;
  }
  summary = swarm::summary_from_json(*result.summary_json);
  // Detection latency: from our SIGKILL of the agent (or of the robot's bridge) to the
  // world (or the observer) seeing the agent's lease expire or the agent leave.
  for (const auto* kills : {&result.killed_at_s, &result.bridge_killed_at_s}) {
    for (const auto& [robot, killed] : *kills) {
      const auto lost = summary.liveliness_lost_at_s.find(robot);
      if (lost != summary.liveliness_lost_at_s.end()) summary.detection_latency_s[robot] = lost->second - killed;
    }
  }
  for (const auto& [index, steps] : result.discovery_server_restarts) {
    spdlog::info("discovery server {} was started again {} time(s), first at step {}", index, steps.size(),
                 steps.front());
  }
  if (!o.processes_json.empty()) {
    std::ofstream out(o.processes_json);
    out << nlohmann::json{{"world_pid", result.world_pid},
                          {"agent_pids", result.agent_pids},
                          {"bridge_pids", result.bridge_pids}}
               .dump()
        << '\n';
    if (!out) {
      spdlog::error("cannot write the process ids to {}", o.processes_json);
      return swarm::kExitError;
    }
  }
  return std::nullopt;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"swarm_launch: run a BC swarm mission (world + agents) and print its summary"};
  LaunchOptions o;
  add_options(app, o);
  CLI11_PARSE(app, argc, argv);
  spdlog::set_default_logger(spdlog::stderr_color_mt("launch"));

  swarm::MissionConfig mission;
  try {
    mission = o.mission_options.load();
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return swarm::kExitBadInput;
  }
  std::optional<swarm::HostPlan> host_plan;
  bool static_endpoints = false;
  if (!o.inproc) {
    try {
      host_plan = make_host_plan(o.hosts_file, o.discovery_name, o.bin_dir, mission, o.bridges);
      static_endpoints = swarm::use_static_discovery(
          o.static_discovery,
          {mission.robots.count, mission.clock.wall(), o.await_agents, host_plan->discovery(), !o.hosts_file.empty()});
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
      return swarm::kExitBadInput;
    }
    spdlog::info("hosts: {}", host_plan->describe());
    if (!o.hosts_file.empty()) {
      // Every host reads the scenario at the same path (a robot computer without it takes
      // its mission by DDS: swarm_agent --await-mission).
      std::vector<std::string> files;
      if (!o.mission_options.scenario.empty()) {
        o.mission_options.scenario = std::filesystem::absolute(o.mission_options.scenario).string();
        files.push_back(o.mission_options.scenario);
      }
      const std::string problems = swarm::check_hosts(host_plan->host_checks(), files, kHostCheckTimeoutS);
      if (!problems.empty()) {
        spdlog::error("{}: not every host is ready, nothing was started:\n{}", o.hosts_file, problems);
        return swarm::kExitRunFailed;
      }
    }
  } else if (!o.hosts_file.empty()) {
    spdlog::error("--hosts: an --inproc run has no processes to place");
    return swarm::kExitBadInput;
  }
  std::optional<swarm::MissionKeystore> keystore;
  // With a manifest, each host's own copy of its processes' enclaves (removed at the end,
  // before the keystore).
  std::optional<swarm::HostEnclaves> host_enclaves;
  if (!o.security_choice.empty()) {
    try {
      keystore.emplace(security_request(o.security_choice, mission, o.inproc, static_endpoints, host_plan, o.bridges,
                                        o.await_agents));
      spdlog::info("DDS-Security: keystore {}{}", keystore->dir(), keystore->made() ? " (made for this mission)" : "");
      if (!o.hosts_file.empty()) {
        host_enclaves.emplace(keystore->dir(), *host_plan, o.await_agents);
        for (const auto& [host, names] : host_enclaves->given()) {
          spdlog::info("DDS-Security: host {} got its own {} enclaves ({} ... {})", host, names.size(), names.front(),
                       names.back());
        }
      }
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
      return swarm::kExitBadInput;
    }
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  // The live view reads the run's recording as it grows: --record's file, or a temporary one.
  std::optional<swarm::TemporaryRecording> temporary;
  if (o.live_view && o.record.empty()) {
    try {
      temporary.emplace("swarm_launch_view_");
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
      return swarm::kExitError;
    }
    o.record = temporary->path();
  }
  if (const auto refused = refused_combination(o, mission)) return *refused;
  if (o.inproc && o.step_period_ms > 0)
    spdlog::warn("--step-period-ms {}: an --inproc run is not paced", o.step_period_ms);
  if (o.step_period_ms < 0) o.step_period_ms = o.live_view && !o.inproc ? 20 : 0;
  KillRequests kill_requests(mission.robots.count);
  std::unique_ptr<swarm::ViewServer> view;
  if (o.live_view) {
    try {
      view = start_view(o.view_host, o.view_port, o.record, o.inproc ? nullptr : &kill_requests);
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
      return swarm::kExitBadInput;
    }
  }

  try {
    swarm::ProgressBar bar(!o.quiet, mission.robots.count, mission.termination.max_steps);
    auto progress = [&bar](swarm::Step k, double pct, int live) { bar.update(k, pct, live); };
    std::string json_text;  // the summary JSON as the driver wrote it
    swarm::RunSummary summary;
    if (o.inproc) {
      std::unique_ptr<swarm::RunRecorder> recorder;
      swarm::StepObserver observe;
      if (!o.record.empty()) {
        const swarm::WorldSim start(mission);
        recorder = std::make_unique<swarm::RunRecorder>(o.record, start, o.record_every, o.mission_options.args_text());
        observe = [&recorder](const swarm::WorldSim& world, const auto& commands) {
          recorder->record(world, commands);
        };
      }
      summary = swarm::run_inproc(mission, progress, observe);
      if (recorder) recorder->finish(summary);  // the last step is written: the run is done
      json_text = swarm::to_json(summary) + "\n";
    } else {
      swarm::LocalLaunchPlan plan =
          local_plan(o, mission, *host_plan, static_endpoints, keystore && !host_enclaves ? &*keystore : nullptr,
                     view ? &kill_requests : nullptr);
      if (const auto failed = run_processes(plan, o, progress, bar, summary)) return *failed;
      json_text = swarm::to_json(summary) + "\n";
    }
    bar.finish();
    std::cout << "Summary (" << summary.driver << ")\n" << swarm::to_table(summary) << std::flush;
    if (!o.summary_json.empty()) {
      std::ofstream out(o.summary_json);
      out << json_text;
      if (!out) {
        spdlog::error("cannot write the summary to {}", o.summary_json);
        return swarm::kExitError;
      }
    }
    if (view) linger(*view, o.view_linger_s);
    if (mission.termination.require_full_coverage && !summary.full_coverage) {
      spdlog::error("run failed: coverage {:.2f}% after {} steps (the scenario requires full coverage)",
                    summary.coverage_pct, summary.steps);
      return swarm::kExitIncomplete;
    }
    if (mission.trapping.enabled && mission.trapping.hold_steps > 0 && !summary.time_to_trap) {
      spdlog::error("run failed: the targets were not trapped in {} steps", summary.steps);
      return swarm::kExitIncomplete;
    }
    return swarm::kExitOk;
  } catch (const BadOption& e) {
    spdlog::error("{}", e.what());
    return swarm::kExitBadInput;
  } catch (const swarm::FrameError& e) {
    spdlog::error("{}", e.what());  // the scenario places robots the swarm cannot localize
    return swarm::kExitBadInput;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return swarm::kExitError;
  }
}
