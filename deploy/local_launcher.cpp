#include "deploy/local_launcher.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <spdlog/spdlog.h>

#include <cerrno>
#include <csignal>
#include <optional>
#include <regex>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <set>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "common/clock_seconds.hpp"

extern char** environ;

namespace swarm {
namespace {

using Clock = std::chrono::steady_clock;

struct Child {
  std::string name;
  pid_t pid = -1;
  bool running = true;
  int status = 0;
  /// Killed on schedule (--kill): its end is expected.
  bool killed_on_schedule = false;
  /// Killed (SIGKILL) by someone else: a robot failure the swarm takes over, not a crash.
  bool killed_from_outside = false;
  /// Killed (SIGKILL) on a request of the live view: the same.
  bool killed_on_request = false;
  /// Stopped on schedule (--stop), and let go on since.
  bool stopped = false;
  bool continued = false;
  /// A restarted agent (--restart): it must end well even though its robot died once.
  bool restarted = false;
  /// An agent that found its robot lost (kExitRobotLost) and left the swarm.
  bool robot_lost = false;
  /// Its end is no failure of the run whatever it is.
  bool end_expected() const {
    return (killed_on_schedule && !restarted) || killed_from_outside || killed_on_request || robot_lost;
  }
};

/// A restarted agent starts once the killed one's participant lease (3 s, deploy/qos)
/// has run out, so that its peers have let the old writers go; and at most this many
/// steps before it is back (it waits for its snapshot until then).
constexpr auto kRestartAfterKill = std::chrono::milliseconds(3500);
constexpr Step kRestartLeadSteps = 100;

/// SIGCONT for a child stopped on schedule.
void go_on(Child& c, Step world_step) {
  if (!c.stopped || c.continued) return;
  c.continued = true;
  if (c.running) kill(c.pid, SIGCONT);
  spdlog::info("let {} (pid {}) go on at step {}", c.name, c.pid, world_step);
}

/// Starts `argv` with stdout to `stdout_fd` (-1: inherited). @throws std::runtime_error.
pid_t spawn(const std::vector<std::string>& argv, int stdout_fd) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (stdout_fd >= 0) posix_spawn_file_actions_adddup2(&actions, stdout_fd, STDOUT_FILENO);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("cannot start " + argv[0] + ": " + std::strerror(rc));
  return pid;
}

std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exit code " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("signal ") + strsignal(WTERMSIG(status));
  return "status " + std::to_string(status);
}

/// Reaps exited children without blocking.
void reap(std::vector<Child>& children) {
  for (auto& c : children) {
    if (!c.running) continue;
    int status = 0;
    const pid_t r = waitpid(c.pid, &status, WNOHANG);
    if (r == c.pid || (r < 0 && errno == ECHILD)) {
      c.running = false;
      c.status = status;
    }
  }
}

bool any_running(const std::vector<Child>& children) {
  for (const auto& c : children) {
    if (c.running) return true;
  }
  return false;
}

/// SIGTERM, then SIGKILL after `grace`, and reap.
void stop_all(std::vector<Child>& children, std::chrono::milliseconds grace) {
  for (auto& c : children) {
    if (!c.running) continue;
    kill(c.pid, SIGTERM);
    kill(c.pid, SIGCONT);  // a child stopped on schedule acts on SIGTERM only once it goes on
  }
  const auto deadline = Clock::now() + grace;
  while (any_running(children) && Clock::now() < deadline) {
    reap(children);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  for (auto& c : children) {
    if (!c.running) continue;
    kill(c.pid, SIGKILL);
    waitpid(c.pid, &c.status, 0);
    c.running = false;
  }
}

/// SIGKILLs the world and starts it again with `--resume checkpoint`, its progress on a
/// new pipe whose read end replaces `progress_fd`. @throws std::runtime_error.
void restart_world(Child& world, int& progress_fd, const std::string& checkpoint, std::vector<std::string> args,
                   const std::string& summary_path) {
  kill(world.pid, SIGKILL);
  waitpid(world.pid, &world.status, 0);
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  close(progress_fd);
  progress_fd = fds[0];
  args.insert(args.end(), {"--progress-lines", "--summary-json", summary_path, "--resume", checkpoint});
  world.pid = spawn(args, fds[1]);
  close(fds[1]);
  world.running = true;
  world.status = 0;
}

/// The robots the world's summary at `path` lists as dead (killed, stopped or lost) and
/// not back;
/// none if it wrote no summary.
std::set<int> robots_declared_dead(const std::string& path) {
  std::set<int> dead;
  std::ifstream in(path);
  if (!in) return dead;
  std::ostringstream text;
  text << in.rdbuf();
  try {
    const RunSummary s = summary_from_json(text.str());
    for (const auto& f : s.failures) {
      // One that came back (a new incarnation) must end well like any other.
      if (declares_dead(f.kind) && s.rejoins.count(f.robot) == 0) dead.insert(f.robot);
    }
  } catch (const std::exception& e) {
    spdlog::warn("the world's summary cannot be read: {}", e.what());
  }
  return dead;
}

/// Parses the world's "progress STEP PCT LIVE" lines out of `buffer`.
void parse_progress(std::string& buffer, const ProgressFn& progress) {
  std::size_t nl;
  while ((nl = buffer.find('\n')) != std::string::npos) {
    std::istringstream line(buffer.substr(0, nl));
    buffer.erase(0, nl + 1);
    std::string word;
    Step k = 0;
    double pct = 0.0;
    int live = 0;
    if (line >> word >> k >> pct >> live && word == "progress" && progress) progress(k, pct, live);
  }
}

}  // namespace

namespace {

bool any_segment_file() {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/dev/shm", ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("fastrtps_", 0) == 0 && name.rfind("fastrtps_port", 0) != 0) return true;
  }
  return false;
}

}  // namespace

void clean_dead_shared_memory(int domain) {
  // Segments (and their locks) of dead participants: Fast DDS's own tool (fastdds-tools).
  // Once (in ctest, not reproduced since) a segment of a just-stopped child was left
  // behind, so a second pass follows when segment files remain.
  for (int pass = 0; pass < 2; ++pass) {
    if (pass > 0) {
      if (!any_segment_file()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    if (std::system("fastdds shm clean > /dev/null 2>&1") != 0) spdlog::debug("'fastdds shm clean' failed");
  }
  // Port files of this domain that no live process holds: a port is in use while some
  // process holds the flock of its "_el" file (Fast DDS's RobustExclusiveLock). The tool
  // above leaves port files whose processes were killed before they made that file.
  const int first = 7400 + 250 * domain;
  const std::regex port_file(R"(^(sem\.)?fastrtps_port(\d+)(_el|_mutex)?$)");
  std::set<int> ports;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/dev/shm", ec)) {
    std::smatch m;
    const std::string name = entry.path().filename().string();
    if (!std::regex_match(name, m, port_file)) continue;
    const int port = std::stoi(m[2].str());
    if (port >= first && port < first + 250) ports.insert(port);
  }
  for (int port : ports) {
    const std::string base = "/dev/shm/fastrtps_port" + std::to_string(port);
    const int lock = open((base + "_el").c_str(), O_RDWR | O_CLOEXEC);
    if (lock >= 0 && flock(lock, LOCK_EX | LOCK_NB) != 0) {
      close(lock);  // held by a live participant
      continue;
    }
    for (const std::string& f : {base, base + "_el", "/dev/shm/sem.fastrtps_port" + std::to_string(port) + "_mutex"}) {
      std::filesystem::remove(f, ec);
    }
    if (lock >= 0) close(lock);
  }
}

namespace {

/// Holds an exclusive lock on a DDS domain for this host's swarm_launch runs.
class DomainLock {
 public:
  explicit DomainLock(int domain) {
    const std::string path = (std::filesystem::temp_directory_path() / ("swarm-bc-domain-" + std::to_string(domain) + ".lock")).string();
    fd_ = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0 || flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      if (fd_ >= 0) close(fd_);
      fd_ = -1;
      throw std::runtime_error("DDS domain " + std::to_string(domain) +
                               " is in use by another swarm_launch on this host; pick another with --domain");
    }
  }
  ~DomainLock() {
    if (fd_ >= 0) close(fd_);
  }
  DomainLock(const DomainLock&) = delete;
  DomainLock& operator=(const DomainLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace

LocalLaunchResult launch_local(const LocalLaunchPlan& plan, const ProgressFn& progress,
                               const std::atomic<bool>& interrupt) {
  LocalLaunchResult result;
  std::signal(SIGCHLD, SIG_DFL);  // an inherited SIG_IGN would make waitpid lose the children
  std::optional<DomainLock> domain_lock;
  try {
    domain_lock.emplace(plan.domain);
  } catch (const std::exception& e) {
    result.failure = e.what();
    return result;
  }
  const auto summary_path = std::filesystem::temp_directory_path() /
                            ("swarm_launch_" + std::to_string(getpid()) + "_summary.json");
  std::filesystem::remove(summary_path);
  const auto checkpoint_path = std::filesystem::temp_directory_path() /
                               ("swarm_launch_" + std::to_string(getpid()) + "_world.ckpt");

  int pipe_fds[2];
  if (pipe2(pipe_fds, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));

  std::vector<Child> children;
  int restarted_agents = 0;
  auto stats_file = [&plan](const std::string& name) {
    return (std::filesystem::path(plan.stats_dir) / (name + ".json")).string();
  };
  auto args_for = [&](const std::string& binary) {
    std::vector<std::string> a{(std::filesystem::path(plan.bin_dir) / binary).string()};
    a.insert(a.end(), plan.mission_args.begin(), plan.mission_args.end());
    a.insert(a.end(), plan.child_args.begin(), plan.child_args.end());
    return a;
  };
  // A new process for robot `robot`, to rejoin (swarm_agent --rejoin), in `c`.
  // @returns false (and the failure set) if it cannot be started.
  auto start_rejoining = [&](Child& c, int robot, const char* why) {
    auto agent_args = args_for("swarm_agent");
    agent_args.insert(agent_args.end(), {"--id", std::to_string(robot), "--rejoin"});
    if (!plan.stats_dir.empty()) {
      agent_args.insert(agent_args.end(), {"--stats-json", stats_file("agent_" + std::to_string(robot) + "_" +
                                                                      std::to_string(++restarted_agents))});
    }
    try {
      c = Child{"swarm_agent " + std::to_string(robot) + " (" + why + ")", spawn(agent_args, -1)};
    } catch (const std::exception& e) {
      result.failure = std::string("restarting an agent: ") + e.what();
      return false;
    }
    c.restarted = true;
    result.restarted_pids[robot] = c.pid;
    return true;
  };
  try {
    const char* world_binary = plan.bridges ? "swarm_observe" : "swarm_world";
    auto world_args = args_for(world_binary);
    world_args.insert(world_args.end(), plan.world_args.begin(), plan.world_args.end());
    world_args.insert(world_args.end(), {"--progress-lines", "--summary-json", summary_path.string()});
    if (plan.kill_world_at) world_args.insert(world_args.end(), {"--checkpoint", checkpoint_path.string()});
    if (!plan.stats_dir.empty()) world_args.insert(world_args.end(), {"--stats-json", stats_file("world")});
    children.push_back(Child{world_binary, spawn(world_args, pipe_fds[1])});
    result.world_pid = children.back().pid;
    for (int i = 0; i < plan.robots; ++i) {
      auto agent_args = args_for("swarm_agent");
      agent_args.insert(agent_args.end(), {"--id", std::to_string(i)});
      if (!plan.stats_dir.empty()) agent_args.insert(agent_args.end(), {"--stats-json", stats_file("agent_" + std::to_string(i))});
      if (!plan.replica_trace_dir.empty()) {
        agent_args.insert(agent_args.end(),
                          {"--replica-trace", (std::filesystem::path(plan.replica_trace_dir) /
                                               ("agent_" + std::to_string(i) + ".jsonl")).string()});
      }
      children.push_back(Child{"swarm_agent " + std::to_string(i), spawn(agent_args, -1)});
      result.agent_pids.push_back(children.back().pid);
      spdlog::debug("started swarm_agent {} as pid {}", i, children.back().pid);
    }
    // Bridges after the agents: children[1 + i] stays robot i's agent.
    for (int i = 0; plan.bridges && i < plan.robots; ++i) {
      auto bridge_args = args_for("swarm_bridge_sim");
      bridge_args.insert(bridge_args.end(), {"--id", std::to_string(i)});
      children.push_back(Child{"swarm_bridge_sim " + std::to_string(i), spawn(bridge_args, -1)});
      result.bridge_pids.push_back(children.back().pid);
    }
  } catch (const std::exception& e) {
    close(pipe_fds[0]);
    close(pipe_fds[1]);
    stop_all(children, std::chrono::milliseconds(2000));
    clean_dead_shared_memory(plan.domain);
    result.failure = e.what();
    return result;
  }
  close(pipe_fds[1]);

  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(plan.timeout_s));
  std::string buffer;
  bool world_open = true;
  Step world_step = 0;
  while (result.failure.empty()) {
    if (world_open) {
      pollfd p{pipe_fds[0], POLLIN, 0};
      if (poll(&p, 1, 100) > 0) {
        char chunk[4096];
        const ssize_t n = read(pipe_fds[0], chunk, sizeof chunk);
        if (n > 0) {
          buffer.append(chunk, static_cast<std::size_t>(n));
          parse_progress(buffer, [&](Step k, double pct, int live) {
            world_step = k;
            if (progress) progress(k, pct, live);
          });
        } else if (n == 0) {
          world_open = false;
        }
      }
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    for (const auto& f : plan.kills) {
      if (!f.declares_dead()) continue;  // hardware failures: the world simulates them
      Child& c = children[static_cast<std::size_t>(f.robot) + 1];
      if (f.kind == FailureSpec::Kind::kStop) {
        if (world_step >= static_cast<Step>(f.step) && !c.stopped) {
          c.stopped = true;
          if (c.running) kill(c.pid, SIGSTOP);
          spdlog::info("stopped {} (pid {}) at step {} as scheduled", c.name, c.pid, world_step);
        }
        if (world_step >= static_cast<Step>(f.step + f.stop_steps)) go_on(c, world_step);
        continue;
      }
      if (world_step >= static_cast<Step>(f.step) && !c.killed_on_schedule) {
        c.killed_on_schedule = true;
        if (c.running) {
          kill(c.pid, SIGKILL);
          result.killed_at_s[f.robot] = steady_now_s();
        }
        spdlog::info("killed {} (pid {}) at step {} as scheduled", c.name, c.pid, world_step);
      }
    }
    for (const auto& [robot, step] : plan.bridge_kills) {
      Child& c = children[static_cast<std::size_t>(plan.robots + robot) + 1];
      if (world_step < step || c.killed_on_schedule) continue;
      c.killed_on_schedule = true;
      if (c.running) {
        kill(c.pid, SIGKILL);
        result.bridge_killed_at_s[robot] = steady_now_s();
      }
      spdlog::info("killed {} (pid {}) at step {} as scheduled: the robot dies", c.name, c.pid, world_step);
    }
    if (plan.take_kill_requests) {
      for (int robot : plan.take_kill_requests()) {
        if (robot < 0 || robot >= plan.robots) continue;
        Child& c = children[static_cast<std::size_t>(robot) + 1];
        if (!c.running || c.end_expected()) continue;
        c.killed_on_request = true;
        kill(c.pid, SIGKILL);
        result.killed_at_s[robot] = steady_now_s();
        spdlog::info("killed {} (pid {}) at step {} on request (live view)", c.name, c.pid, world_step);
      }
    }
    for (const auto& r : plan.restarts) {
      Child& c = children[static_cast<std::size_t>(r.robot) + 1];
      const auto killed = result.killed_at_s.find(r.robot);
      if (!c.killed_on_schedule || c.running || c.restarted || killed == result.killed_at_s.end() ||
          world_step + kRestartLeadSteps + 1 < static_cast<Step>(r.step)) {
        continue;
      }
      const double now = steady_now_s();
      if (now - killed->second < std::chrono::duration<double>(kRestartAfterKill).count()) continue;
      if (!start_rejoining(c, r.robot, "restarted")) break;
      c.killed_on_schedule = true;  // its kill is done
      spdlog::info("restarted swarm_agent {} as pid {} at step {} (back from step {})", r.robot, c.pid, world_step,
                   r.step);
    }
    if (!result.failure.empty()) break;
    if (plan.kill_world_at && result.world_restarts.empty() && world_step >= *plan.kill_world_at &&
        children[0].running) {
      try {
        auto world_args = args_for("swarm_world");
        world_args.insert(world_args.end(), plan.world_args.begin(), plan.world_args.end());
        if (!plan.stats_dir.empty()) world_args.insert(world_args.end(), {"--stats-json", stats_file("world")});
        restart_world(children[0], pipe_fds[0], checkpoint_path.string(), world_args, summary_path.string());
        result.world_restarts.push_back(world_step);
        result.world_pid = children[0].pid;
        world_open = true;
        buffer.clear();
        spdlog::info("killed swarm_world at step {} as scheduled; restarted it from its checkpoint as pid {}",
                     world_step, children[0].pid);
      } catch (const std::exception& e) {
        result.failure = std::string("restarting swarm_world: ") + e.what();
        break;
      }
    }
    reap(children);
    if (!children[0].running) break;  // the world ended the run
    for (std::size_t i = 1; i < children.size(); ++i) {
      auto& c = children[i];
      if (!c.running && !c.end_expected() && WIFSIGNALED(c.status) && WTERMSIG(c.status) == SIGKILL) {
        c.killed_from_outside = true;
        spdlog::warn("{} (pid {}) was killed (SIGKILL) at step {}, not by this launcher: the world declares it "
                     "lost once its lease expires, and the others take over",
                     c.name, c.pid, world_step);
      }
      // Declared dead while its process lived: a new process rejoins in its place.
      const bool agent = i <= static_cast<std::size_t>(plan.robots);
      if (agent && !c.running && !c.end_expected() && WIFEXITED(c.status) && WEXITSTATUS(c.status) == kExitToRejoin) {
        if (!start_rejoining(c, static_cast<int>(i) - 1, "rejoining")) break;
        spdlog::info("swarm_agent {} was declared dead; started pid {} to rejoin at step {}", i - 1, c.pid, world_step);
        continue;
      }
      // An agent whose robot died (its bridge) leaves the swarm; the others take over.
      if (agent && !c.running && !c.end_expected() && WIFEXITED(c.status) && WEXITSTATUS(c.status) == kExitRobotLost) {
        c.robot_lost = true;
        spdlog::info("{} (pid {}) found its robot lost and left the swarm at step {}", c.name, c.pid, world_step);
        continue;
      }
      // An agent ends with 0 once it read the end of the run, maybe before the world exits.
      if (!c.running && !c.end_expected() && !(WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0)) {
        result.failure = c.name + " (pid " + std::to_string(c.pid) + ") ended before the world: " +
                         describe_status(c.status);
        break;
      }
    }
    if (!result.failure.empty()) break;
    if (interrupt) {
      result.interrupted = true;
      result.failure = "interrupted";
    } else if (Clock::now() > deadline) {
      result.failure = "timed out after " + std::to_string(plan.timeout_s) + " s";
    }
  }
  if (!children[0].running) {
    const int status = children[0].status;
    result.world_exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (result.failure.empty() && !(result.world_exit_code == 0 || result.world_exit_code == 3)) {
      result.failure = "swarm_world ended with " + describe_status(status);
    }
    // The agents end on their own once they read the end of the run (a stopped one, once
    // it goes on and reads that it was declared dead).
    for (auto& c : children) go_on(c, world_step);
    const auto agents_deadline = Clock::now() + std::chrono::seconds(5);
    while (any_running(children) && Clock::now() < agents_deadline) {
      reap(children);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  stop_all(children, std::chrono::milliseconds(5000));
  close(pipe_fds[0]);  // only now: a world still running must not die of SIGPIPE
  const std::set<int> dead = robots_declared_dead(summary_path.string());
  for (std::size_t i = 1; i < children.size() && result.failure.empty(); ++i) {
    const int status = children[i].status;
    // A robot the world declared dead may end any way (one stopped by hand and left
    // stopped gets SIGTERM from stop_all): its end is no failure of the run.
    const bool may_end_any_way = i <= static_cast<std::size_t>(plan.robots) && dead.count(static_cast<int>(i) - 1) > 0;
    if (!children[i].end_expected() && !may_end_any_way &&
        !(WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
      result.failure = children[i].name + " (pid " + std::to_string(children[i].pid) + ") ended with " +
                       describe_status(status);
    }
  }
  clean_dead_shared_memory(plan.domain);
  std::filesystem::remove(checkpoint_path);

  if (std::ifstream in(summary_path); in) {
    std::ostringstream text;
    text << in.rdbuf();
    result.summary_json = text.str();
  }
  std::filesystem::remove(summary_path);
  if (result.failure.empty() && !result.summary_json) {
    result.failure = std::string(plan.bridges ? "swarm_observe" : "swarm_world") + " wrote no summary";
  }
  return result;
}

}  // namespace swarm
