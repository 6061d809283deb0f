#pragma once
/// One child of the launcher, on this host or on another one: it owns its pid,
/// its pipes and its role, and every signal the launcher sends it goes through
/// it.
#include <sys/types.h>

#include <optional>
#include <string>
#include <vector>

namespace swarm {

/// What a process is in the mission.
struct Role {
  enum class Kind { kWorld, kObserver, kAgent, kBridge, kDiscoveryServer };
  Kind kind = Kind::kWorld;
  /// Robot id (agent, bridge) or server index (discovery server); 0 otherwise.
  int index = 0;

  static Role world() { return {Kind::kWorld, 0}; }
  static Role observer() { return {Kind::kObserver, 0}; }
  static Role agent(int robot) { return {Kind::kAgent, robot}; }
  static Role bridge(int robot) { return {Kind::kBridge, robot}; }
  static Role discovery_server(int index) { return {Kind::kDiscoveryServer, index}; }
  /// "swarm_world", "swarm_agent 3", "discovery server 1", ...
  std::string name() const;
  bool operator==(const Role& other) const { return kind == other.kind && index == other.index; }
};

/// How a host is reached. Local: `prefix` empty, a binary runs as a child of
/// the launcher. Otherwise `prefix` is a command that runs the ONE shell
/// command line it gets as its last argument on that host: `ssh -o
/// BatchMode=yes user@robot3`, or `ip netns exec ns1 sh -c` for the tests'
/// namespace hosts. Both go through the same code.
struct HostAccess {
  /// Name of the host in the manifest ("" for this host without a manifest).
  std::string name;
  std::vector<std::string> prefix;
  /// Folder of the swarm-bc binaries on that host.
  std::string bin_dir;
  /// Arguments every swarm-bc process on that host gets (discovery profile,
  /// peers, ...).
  std::vector<std::string> extra_args;
  /// What swarm-bc binaries are run with there (an emulator such as qemu-aarch64).
  std::vector<std::string> run_with;

  bool local() const { return prefix.empty(); }
  /// The argv that runs `command` (argv[0] a path on the host) on the host.
  std::vector<std::string> wrap(const std::vector<std::string>& command) const;
  /// The argv that runs a shell command line on the host (e.g. a check before
  /// the run).
  std::vector<std::string> wrap_shell(const std::string& line) const;
};

/// `text` quoted for a POSIX shell ('...' with ' written as '\'').
std::string shell_quote(const std::string& text);

/// A pipe end that closes itself.
class Fd {
 public:
  Fd() = default;
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() { reset(); }
  Fd(Fd&& other) noexcept : fd_(other.release()) {}
  Fd& operator=(Fd&& other) noexcept {
    if (this != &other) reset(other.release());
    return *this;
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  int release() {
    const int fd = fd_;
    fd_ = -1;
    return fd;
  }
  void reset(int fd = -1);

 private:
  int fd_ = -1;
};

/// What the launcher knows about why a process ended (or will end).
struct ProcessFate {
  /// Killed on schedule (--kill, --kill-bridge, a server kill): its end is
  /// expected.
  bool killed_on_schedule = false;
  /// Killed (SIGKILL) by someone else: a robot failure the swarm takes over,
  /// not a crash.
  bool killed_from_outside = false;
  /// Killed (SIGKILL) on a request of the live view: the same.
  bool killed_on_request = false;
  /// Stopped on schedule (--stop), and let go on since.
  bool stopped = false;
  bool continued = false;
  /// A restarted agent (--restart): it must end well even though its robot died
  /// once.
  bool restarted = false;
  /// An agent that found its robot lost (kExitRobotLost) and left the swarm.
  bool robot_lost = false;
  /// A discovery server: it serves until the launcher stops it.
  bool serves_until_stopped = false;
  /// Its end is no failure of the run whatever it is.
  bool end_expected() const {
    return (killed_on_schedule && !restarted) || killed_from_outside || killed_on_request || robot_lost ||
           serves_until_stopped;
  }
};

/// A started child. Its stdout can go to a pipe (the world's progress lines);
/// on a remote host its stderr goes to a pipe too, which the launcher prints
/// with the host's name in front. A remote process first prints "swarm-pid PID"
/// on stderr, so that the launcher can signal it there.
class Process {
 public:
  /// Starts `command` (argv[0] a path on `host`). @throws std::runtime_error if
  /// it cannot be started.
  Process(Role role, HostAccess host, const std::vector<std::string>& command, bool capture_stdout);
  ~Process();
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;
  Process(Process&&) = delete;
  Process& operator=(Process&&) = delete;

  const Role& role() const { return role_; }
  const HostAccess& host() const { return host_; }
  /// The local pid: the process itself, or the command that reaches its host.
  pid_t pid() const { return pid_; }
  /// "swarm_agent 3 (pid 1234)" or "swarm_agent 3 on host2 (pid 77)".
  std::string label() const;
  bool running() const { return running_; }
  /// waitpid status once it ended.
  int status() const { return status_; }
  bool exited_with(int code) const;
  bool killed_by(int signal) const;

  /// Sends `signal`: kill(2) on this host, `kill -SIG PID` through the host's
  /// prefix otherwise. A process that ended is left alone. @returns false if it
  /// could not be sent.
  bool signal(int signal);
  /// Reaps it if it ended; @returns true if it ended just now.
  bool poll_exit();
  /// Waits for its end.
  void wait_exit();

  /// Read end of its stdout (-1 if not captured) and of its log (-1 if
  /// inherited).
  int stdout_fd() const { return stdout_.get(); }
  int log_fd() const { return log_.get(); }
  void close_stdout() { stdout_.reset(); }
  void close_log() { log_.reset(); }
  /// The pid on its host (remote: read from its first log line, waiting up to
  /// `timeout_s`). @returns nullopt if it did not say.
  std::optional<pid_t> remote_pid(double timeout_s = 10.0);
  /// What it wrote on its log pipe before its pid line was read (to be
  /// printed).
  std::string take_early_log();

  ProcessFate fate;

 private:
  Role role_;
  HostAccess host_;
  pid_t pid_ = -1;
  bool running_ = true;
  int status_ = 0;
  Fd stdout_;
  Fd log_;
  std::optional<pid_t> remote_pid_;
  std::string early_log_;
};

/// What a short command on a host did.
struct HostCommandResult {
  /// It ran to its end within the time given.
  bool finished = false;
  /// Its waitpid status (finished only).
  int status = 0;
  /// Its stdout and stderr together.
  std::string output;
  bool ok() const;
};
/// Runs one shell line on `host` (through its prefix) and waits up to `timeout_s`.
HostCommandResult run_on_host(const HostAccess& host, const std::string& line, double timeout_s);

/// "exit code 3", "signal Killed", ...
std::string describe_status(int status);

}  // namespace swarm
