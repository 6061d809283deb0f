#include "deploy/local_launcher.hpp"

#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <list>
#include <set>
#include <sstream>
#include <stdexcept>

#include "common/clock_seconds.hpp"
#include "common/exit_codes.hpp"
#include "common/participant_ids.hpp"
#include "common/summary.hpp"
#include "deploy/domain_hygiene.hpp"
#include "deploy/supervisor.hpp"

namespace swarm {
namespace {

using Clock = std::chrono::steady_clock;

/// A restarted agent starts once the killed one's participant lease (3 s,
/// deploy/qos) has run out, so that its peers have let the old writers go; and
/// at most this many steps before it is back (it waits for its snapshot until
/// then).
constexpr auto kRestartAfterKill = std::chrono::milliseconds(3500);
constexpr Step kRestartLeadSteps = 100;

/// The steps the launcher acts at (its schedule): the world or observer prints a progress
/// line at each (--progress-at), and between them only every 0.1 s.
std::vector<Step> schedule_steps(const LocalLaunchPlan& plan) {
  std::vector<Step> steps;
  for (const auto& f : plan.kills) {
    if (!f.declares_dead()) continue;
    steps.push_back(static_cast<Step>(f.step));
    if (f.kind == FailureSpec::Kind::kStop) steps.push_back(static_cast<Step>(f.step + f.stop_steps));
  }
  for (const auto& [robot, step] : plan.bridge_kills) steps.push_back(step);
  for (const auto& [index, step] : plan.discovery_server_kills) steps.push_back(step);
  for (const auto& r : plan.restarts) {
    const auto back = static_cast<Step>(r.step);
    steps.push_back(back > kRestartLeadSteps + 1 ? back - kRestartLeadSteps - 1 : 0);
  }
  if (plan.kill_world_at) steps.push_back(*plan.kill_world_at);
  return steps;
}

/// `steps` as one comma-separated argument ("" when there are none).
std::string comma_list(const std::vector<Step>& steps) {
  std::string text;
  for (Step k : steps) text += (text.empty() ? "" : ",") + std::to_string(k);
  return text;
}

/// The robots `summary` lists as dead (killed, stopped or lost) and not back.
std::set<int> robots_declared_dead(const std::optional<std::string>& summary_json) {
  std::set<int> dead;
  if (!summary_json) return dead;
  try {
    const RunSummary s = summary_from_json(*summary_json);
    for (const auto& f : s.failures) {
      // One that came back (a new incarnation) must end well like any other.
      if (declares_dead(f.kind) && s.rejoins.count(f.robot) == 0) dead.insert(f.robot);
    }
  } catch (const std::exception& e) {
    spdlog::warn("the world's summary cannot be read: {}", e.what());
  }
  return dead;
}

/// One run of a plan: its processes, the schedule of failures acted on them,
/// and the verdict. Each failure action acts on the process of a role, not on
/// an index.
class MissionRun {
 public:
  MissionRun(const LocalLaunchPlan& plan, const ProgressFn& progress, LocalLaunchResult& result)
      : plan_(plan),
        progress_(progress),
        result_(result),
        supervisor_([this](Process& p, const std::string& line) { on_stdout_line(p, line); }),
        checkpoint_path_(
            (std::filesystem::temp_directory_path() / ("swarm_launch_" + std::to_string(getpid()) + "_world.ckpt"))
                .string()) {}
  ~MissionRun() { std::filesystem::remove(checkpoint_path_); }
  MissionRun(const MissionRun&) = delete;
  MissionRun& operator=(const MissionRun&) = delete;

  /// @throws std::runtime_error if a process cannot be started.
  void start();
  void run(const std::atomic<bool>& interrupt);
  /// Stops what still runs and gives the verdict on every process's end.
  void finish();

 private:
  Role world_role() const { return plan_.bridges ? Role::observer() : Role::world(); }
  HostAccess host_for(const Role& role) const;
  std::vector<std::string> command(const Role& role, const char* binary) const;
  std::string stats_file(const std::string& name) const;
  void start_world(bool resume);
  void start_agent(int robot, bool rejoin);
  void on_stdout_line(Process& p, const std::string& line);

  void start_discovery_server(int index, bool restart);
  /// Starts again every discovery server that ended.
  void keep_discovery_servers();
  void act_on_schedule();
  void restart_agents();
  void restart_world_if_due();
  /// The verdict on processes that ended: @returns false when the run is over.
  bool check_ended();

  const LocalLaunchPlan& plan_;
  const ProgressFn& progress_;
  LocalLaunchResult& result_;
  Supervisor supervisor_;
  std::string checkpoint_path_;
  Step world_step_ = 0;
  int restarted_agents_ = 0;
  /// Discovery servers killed on schedule (once each: the one started again stays).
  std::set<int> servers_killed_;
};

HostAccess MissionRun::host_for(const Role& role) const {
  if (plan_.host_for) return plan_.host_for(role);
  HostAccess local;
  local.bin_dir = plan_.bin_dir;
  return local;
}

std::string MissionRun::stats_file(const std::string& name) const {
  return (std::filesystem::path(plan_.stats_dir) / (name + ".json")).string();
}

std::vector<std::string> MissionRun::command(const Role& role, const char* binary) const {
  const HostAccess host = host_for(role);
  std::vector<std::string> a{(std::filesystem::path(host.bin_dir) / binary).string()};
  a.insert(a.end(), plan_.mission_args.begin(), plan_.mission_args.end());
  a.insert(a.end(), plan_.child_args.begin(), plan_.child_args.end());
  a.insert(a.end(), host.extra_args.begin(), host.extra_args.end());
  return a;
}

void MissionRun::start_world(bool resume) {
  const Role role = world_role();
  auto args = command(role, plan_.bridges ? "swarm_observe" : "swarm_world");
  args.insert(args.end(), plan_.world_args.begin(), plan_.world_args.end());
  args.push_back("--progress-lines");
  if (const std::string at = comma_list(schedule_steps(plan_)); !at.empty()) args.insert(args.end(), {"--progress-at", at});
  if (plan_.kill_world_at && !resume) args.insert(args.end(), {"--checkpoint", checkpoint_path_});
  if (resume) args.insert(args.end(), {"--resume", checkpoint_path_});
  if (!plan_.stats_dir.empty()) args.insert(args.end(), {"--stats-json", stats_file("world")});
  result_.world_pid = supervisor_.start(role, host_for(role), args, true).pid();
}

void MissionRun::start_agent(int robot, bool rejoin) {
  const Role role = Role::agent(robot);
  auto args = command(role, "swarm_agent");
  args.insert(args.end(), plan_.agent_args.begin(), plan_.agent_args.end());
  args.insert(args.end(), {"--id", std::to_string(robot)});
  if (rejoin) args.push_back("--rejoin");
  if (!plan_.stats_dir.empty()) {
    const std::string name = "agent_" + std::to_string(robot);
    args.insert(args.end(),
                {"--stats-json", stats_file(rejoin ? name + "_" + std::to_string(++restarted_agents_) : name)});
  }
  if (!plan_.replica_trace_dir.empty() && !rejoin) {
    args.insert(
        args.end(),
        {"--replica-trace",
         (std::filesystem::path(plan_.replica_trace_dir) / ("agent_" + std::to_string(robot) + ".jsonl")).string()});
  }
  Process& p = supervisor_.start(role, host_for(role), args, false);
  if (rejoin) {
    p.fate.restarted = true;
    result_.restarted_pids[robot] = p.pid();
  } else {
    result_.agent_pids.push_back(p.pid());
  }
  spdlog::debug("started {}", p.label());
}

void MissionRun::on_stdout_line(Process&, const std::string& line) {
  if (line.rfind(kSummaryLinePrefix, 0) == 0) {
    result_.summary_json = line.substr(std::string(kSummaryLinePrefix).size());
    return;
  }
  std::istringstream in(line);
  std::string word;
  Step k = 0;
  double pct = 0.0;
  int live = 0;
  if (in >> word >> k >> pct >> live && word == "progress") {
    world_step_ = k;
    if (progress_) progress_(k, pct, live);
  }
}

void MissionRun::start_discovery_server(int index, bool restart) {
  const Role role = Role::discovery_server(index);
  const auto& commands = plan_.discovery_servers.at(static_cast<std::size_t>(index));
  Process& p = supervisor_.start(role, host_for(role), restart ? commands.restart : commands.start, false);
  p.fate.serves_until_stopped = true;
  spdlog::info("started {}", p.label());
}

void MissionRun::keep_discovery_servers() {
  for (std::size_t i = 0; i < plan_.discovery_servers.size(); ++i) {
    const int index = static_cast<int>(i);
    Process* p = supervisor_.find(Role::discovery_server(index));
    if (p == nullptr || p->running()) continue;
    spdlog::warn("{} ended ({}) at step {}: starting it again from its backup", p->label(),
                 describe_status(p->status()), world_step_);
    start_discovery_server(index, true);
    result_.discovery_server_restarts[index].push_back(world_step_);
  }
}

void MissionRun::start() {
  for (std::size_t i = 0; i < plan_.discovery_servers.size(); ++i) start_discovery_server(static_cast<int>(i), false);
  start_world(false);
  for (int i = 0; plan_.start_agents && i < plan_.robots; ++i) start_agent(i, false);
  for (int i = 0; plan_.bridges && i < plan_.robots; ++i) {
    const Role role = Role::bridge(i);
    auto args = command(role, "swarm_bridge_sim");
    // The observer and every bridge read its true pose, and so does its own participant.
    args.insert(args.end(), {"--id", std::to_string(i), "--await-truth-readers", std::to_string(plan_.robots + 1)});
    result_.bridge_pids.push_back(supervisor_.start(role, host_for(role), args, false).pid());
  }
}

/// SIGCONT for a process stopped on schedule.
void go_on(Process& p, Step world_step) {
  if (!p.fate.stopped || p.fate.continued) return;
  p.fate.continued = true;
  p.signal(SIGCONT);
  spdlog::info("let {} go on at step {}", p.label(), world_step);
}

void MissionRun::act_on_schedule() {
  for (const auto& f : plan_.kills) {
    if (!f.declares_dead()) continue;  // hardware failures: the world simulates them
    Process* p = supervisor_.find(Role::agent(f.robot));
    if (p == nullptr || world_step_ < static_cast<Step>(f.step)) continue;
    if (f.kind == FailureSpec::Kind::kStop) {
      if (!p->fate.stopped) {
        p->fate.stopped = true;
        p->signal(SIGSTOP);
        spdlog::info("stopped {} at step {} as scheduled", p->label(), world_step_);
      }
      if (world_step_ >= static_cast<Step>(f.step + f.stop_steps)) go_on(*p, world_step_);
      continue;
    }
    if (p->fate.killed_on_schedule) continue;
    p->fate.killed_on_schedule = true;
    if (p->signal(SIGKILL)) result_.killed_at_s[f.robot] = steady_now_s();
    spdlog::info("killed {} at step {} as scheduled", p->label(), world_step_);
  }
  for (const auto& [robot, step] : plan_.bridge_kills) {
    Process* p = supervisor_.find(Role::bridge(robot));
    if (p == nullptr || world_step_ < step || p->fate.killed_on_schedule) continue;
    p->fate.killed_on_schedule = true;
    if (p->signal(SIGKILL)) result_.bridge_killed_at_s[robot] = steady_now_s();
    spdlog::info("killed {} at step {} as scheduled: the robot dies", p->label(), world_step_);
  }
  for (const auto& [index, step] : plan_.discovery_server_kills) {
    Process* p = supervisor_.find(Role::discovery_server(index));
    if (p == nullptr || world_step_ < step || !servers_killed_.insert(index).second) continue;
    p->signal(SIGKILL);
    spdlog::info("killed {} at step {} as scheduled", p->label(), world_step_);
  }
  if (!plan_.take_kill_requests) return;
  for (int robot : plan_.take_kill_requests()) {
    Process* p = supervisor_.find(Role::agent(robot));
    if (p == nullptr || !p->running() || p->fate.end_expected()) continue;
    p->fate.killed_on_request = true;
    p->signal(SIGKILL);
    result_.killed_at_s[robot] = steady_now_s();
    spdlog::info("killed {} at step {} on request (live view)", p->label(), world_step_);
  }
}

void MissionRun::restart_agents() {
  for (const auto& r : plan_.restarts) {
    Process* p = supervisor_.find(Role::agent(r.robot));
    const auto killed = result_.killed_at_s.find(r.robot);
    if (p == nullptr || !p->fate.killed_on_schedule || p->running() || p->fate.restarted ||
        killed == result_.killed_at_s.end() || world_step_ + kRestartLeadSteps + 1 < static_cast<Step>(r.step)) {
      continue;
    }
    if (steady_now_s() - killed->second < std::chrono::duration<double>(kRestartAfterKill).count()) continue;
    start_agent(r.robot, true);
    p = supervisor_.find(Role::agent(r.robot));
    p->fate.killed_on_schedule = true;  // its kill is done
    spdlog::info("restarted {} at step {} (back from step {})", p->label(), world_step_, r.step);
  }
}

void MissionRun::restart_world_if_due() {
  Process* world = supervisor_.find(Role::world());
  if (!plan_.kill_world_at || !result_.world_restarts.empty() || world_step_ < *plan_.kill_world_at ||
      world == nullptr || !world->running()) {
    return;
  }
  world->signal(SIGKILL);
  world->wait_exit();
  start_world(true);
  result_.world_restarts.push_back(world_step_);
  spdlog::info(
      "killed swarm_world at step {} as scheduled; restarted it from "
      "its checkpoint as {}",
      world_step_, supervisor_.find(Role::world())->label());
}

bool MissionRun::check_ended() {
  supervisor_.reap();
  const Process* world = supervisor_.find(world_role());
  if (world == nullptr || !world->running()) return false;  // the world ended the run
  for (auto& owned : supervisor_.processes()) {
    Process& p = *owned;
    if (p.running() || p.role() == world_role() || p.fate.end_expected()) continue;
    if (p.killed_by(SIGKILL)) {
      p.fate.killed_from_outside = true;
      spdlog::warn(
          "{} was killed (SIGKILL) at step {}, not by this launcher: "
          "the world declares it lost once its "
          "lease expires, and the others take over",
          p.label(), world_step_);
      continue;
    }
    const bool agent = p.role().kind == Role::Kind::kAgent;
    // Declared dead while its process lived: a new process rejoins in its
    // place.
    if (agent && p.exited_with(kExitToRejoin)) {
      const int robot = p.role().index;
      start_agent(robot, true);  // replaces p
      spdlog::info("swarm_agent {} was declared dead; started {} to rejoin at step {}", robot,
                   supervisor_.find(Role::agent(robot))->label(), world_step_);
      return true;  // the list changed: look again next round
    }
    // An agent whose robot died (its bridge) leaves the swarm; the others take
    // over.
    if (agent && p.exited_with(kExitRobotLost)) {
      p.fate.robot_lost = true;
      spdlog::info("{} found its robot lost and left the swarm at step {}", p.label(), world_step_);
      continue;
    }
    // An agent ends with 0 once it read the end of the run, maybe before the
    // world exits.
    if (!p.exited_with(kExitOk)) {
      result_.failure = p.label() + " ended before the world: " + describe_status(p.status());
      return false;
    }
  }
  return true;
}

void MissionRun::run(const std::atomic<bool>& interrupt) {
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(plan_.timeout_s));
  while (result_.failure.empty()) {
    supervisor_.pump(std::chrono::milliseconds(100));
    act_on_schedule();
    restart_agents();
    restart_world_if_due();
    supervisor_.reap();
    keep_discovery_servers();
    if (!check_ended() || !result_.failure.empty()) break;
    if (interrupt) {
      result_.interrupted = true;
      result_.failure = "interrupted";
    } else if (Clock::now() > deadline) {
      result_.failure = "timed out after " + std::to_string(plan_.timeout_s) + " s";
    }
  }
}

void MissionRun::finish() {
  const Process* world = supervisor_.find(world_role());
  if (world != nullptr && !world->running()) {
    const int status = world->status();
    result_.world_exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (result_.failure.empty() &&
        !(result_.world_exit_code == kExitOk || result_.world_exit_code == kExitIncomplete)) {
      result_.failure = world->label() + " ended with " + describe_status(status);
    }
    // The agents end on their own once they read the end of the run (a stopped
    // one, once it goes on and reads that it was declared dead).
    for (auto& p : supervisor_.processes()) go_on(*p, world_step_);
    // Not for the discovery servers: they serve until stopped.
    supervisor_.await_end(std::chrono::seconds(5),
                          [](const Process& p) { return p.role().kind != Role::Kind::kDiscoveryServer; });
  }
  supervisor_.stop_all(std::chrono::milliseconds(5000));
  const std::set<int> dead = robots_declared_dead(result_.summary_json);
  for (const auto& owned : supervisor_.processes()) {
    const Process& p = *owned;
    if (!result_.failure.empty()) break;
    if (p.role() == world_role()) continue;
    // A robot the world declared dead may end any way (one stopped by hand and
    // left stopped gets SIGTERM from stop_all): its end is no failure of the
    // run.
    const bool may_end_any_way = p.role().kind == Role::Kind::kAgent && dead.count(p.role().index) > 0;
    if (!p.fate.end_expected() && !may_end_any_way && !p.exited_with(kExitOk)) {
      result_.failure = p.label() + " ended with " + describe_status(p.status());
    }
  }
  if (result_.failure.empty() && !result_.summary_json) {
    result_.failure = world_role().name() + " wrote no summary";
  }
}

}  // namespace

LocalLaunchResult launch_local(const LocalLaunchPlan& plan, const ProgressFn& progress,
                               const std::atomic<bool>& interrupt) {
  LocalLaunchResult result;
  std::signal(SIGCHLD,
              SIG_DFL);  // an inherited SIG_IGN would make waitpid lose the children
  // Participant ids past 119 take the next domains' ports (common/participant_ids.hpp).
  std::list<DomainLock> domain_locks;
  try {
    const int highest_id = highest_participant_id(plan.robots, plan.bridges);
    const int last = last_domain_of_ports(plan.domain, highest_id);
    for (int domain = plan.domain; domain <= last; ++domain) domain_locks.emplace_back(domain);
    if (const std::string warning = ephemeral_overlap_warning(plan.domain, mission_ports(plan.domain, highest_id));
        !warning.empty()) {
      spdlog::warn("{}", warning);
    }
  } catch (const std::exception& e) {
    result.failure = e.what();
    return result;
  }
  {
    MissionRun run(plan, progress, result);
    try {
      run.start();
      run.run(interrupt);
    } catch (const std::exception& e) {
      result.failure = e.what();
    }
    run.finish();
  }
  clean_dead_shared_memory(plan.domain);
  return result;
}

}  // namespace swarm
