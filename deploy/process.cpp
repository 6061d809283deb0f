#include "deploy/process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <thread>
#include <utility>

#include "common/clock_seconds.hpp"

extern char** environ;

namespace swarm {
namespace {

/// Starts `argv` with stdout and stderr to the given descriptors (-1:
/// inherited).
/// @throws std::runtime_error.
pid_t spawn(const std::vector<std::string>& argv, int stdout_fd, int stderr_fd) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (stdout_fd >= 0) posix_spawn_file_actions_adddup2(&actions, stdout_fd, STDOUT_FILENO);
  if (stderr_fd >= 0) posix_spawn_file_actions_adddup2(&actions, stderr_fd, STDERR_FILENO);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  // posix_spawnp: a host's prefix names its command (ssh, ip) by name.
  const int rc = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("cannot start " + argv[0] + ": " + std::strerror(rc));
  return pid;
}

std::pair<Fd, Fd> make_pipe() {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  return {Fd(fds[0]), Fd(fds[1])};
}


}  // namespace

std::string Role::name() const {
  switch (kind) {
    case Kind::kWorld:
      return "swarm_world";
    case Kind::kObserver:
      return "swarm_observe";
    case Kind::kAgent:
      return "swarm_agent " + std::to_string(index);
    case Kind::kBridge:
      return "swarm_bridge_sim " + std::to_string(index);
    case Kind::kDiscoveryServer:
      return "discovery server " + std::to_string(index);
  }
  return "?";
}

std::string shell_quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

std::vector<std::string> HostAccess::wrap_shell(const std::string& line) const {
  std::vector<std::string> argv = prefix;
  argv.push_back(line);
  return argv;
}

std::vector<std::string> HostAccess::wrap(const std::vector<std::string>& command) const {
  std::vector<std::string> full = run_with;
  full.insert(full.end(), command.begin(), command.end());
  if (local()) return full;
  // The pid first, on stderr, then the binary in the shell's place (same pid).
  std::string line = "echo swarm-pid $$ >&2; exec";
  for (const auto& word : full) line += " " + shell_quote(word);
  return wrap_shell(line);
}

void Fd::reset(int fd) {
  if (fd_ >= 0) close(fd_);
  fd_ = fd;
}

Process::Process(Role role, HostAccess host, const std::vector<std::string>& command, bool capture_stdout)
    : role_(role), host_(std::move(host)) {
  std::pair<Fd, Fd> out;
  std::pair<Fd, Fd> log;
  if (capture_stdout) out = make_pipe();
  if (!host_.local()) log = make_pipe();
  // A remote process's stdout goes to its log unless captured: both reach the launcher.
  const int stdout_fd = capture_stdout ? out.second.get() : log.second.get();
  pid_ = spawn(host_.wrap(command), stdout_fd, log.second.get());
  stdout_ = std::move(out.first);
  log_ = std::move(log.first);
  if (host_.local()) remote_pid_ = pid_;
}

Process::~Process() {
  // The launcher stops every process before it lets go of them; one still
  // running here (an exception on the way) must not outlive it.
  if (running_) {
    signal(SIGKILL);
    wait_exit();
  }
}

std::string Process::label() const {
  std::string text = role_.name();
  if (!host_.name.empty()) text += " on " + host_.name;
  const pid_t shown = remote_pid_.value_or(pid_);
  return text + " (pid " + std::to_string(shown) + ")";
}

bool Process::exited_with(int code) const { return !running_ && WIFEXITED(status_) && WEXITSTATUS(status_) == code; }

bool Process::killed_by(int signal) const { return !running_ && WIFSIGNALED(status_) && WTERMSIG(status_) == signal; }

std::optional<pid_t> Process::remote_pid(double timeout_s) {
  if (remote_pid_ || log_.get() < 0) return remote_pid_;
  const double deadline = steady_now_s() + timeout_s;
  while (steady_now_s() < deadline) {
    if (const auto nl = early_log_.find('\n'); nl != std::string::npos) {
      const std::string line = early_log_.substr(0, nl);
      if (line.rfind("swarm-pid ", 0) == 0) {
        try {
          remote_pid_ = static_cast<pid_t>(std::stol(line.substr(10)));
        } catch (const std::exception&) {
          return std::nullopt;
        }
        early_log_.erase(0, nl + 1);
        return remote_pid_;
      }
      return std::nullopt;  // something else came first: the host's command
                            // failed
    }
    pollfd p{log_.get(), POLLIN, 0};
    if (poll(&p, 1, 50) > 0) {
      char chunk[512];
      const ssize_t n = read(log_.get(), chunk, sizeof chunk);
      if (n <= 0) return std::nullopt;
      early_log_.append(chunk, static_cast<std::size_t>(n));
    }
  }
  return std::nullopt;
}

std::string Process::take_early_log() { return std::exchange(early_log_, {}); }

bool Process::signal(int sig) {
  if (!running_) return false;
  if (host_.local()) return kill(pid_, sig) == 0;
  const auto target = remote_pid();
  if (!target) return false;
  return run_on_host(host_, "kill -" + std::to_string(sig) + " " + std::to_string(*target), 10.0).ok();
}

bool Process::poll_exit() {
  if (!running_) return false;
  int status = 0;
  const pid_t r = waitpid(pid_, &status, WNOHANG);
  if (r == pid_ || (r < 0 && errno == ECHILD)) {
    running_ = false;
    status_ = status;
    return true;
  }
  return false;
}

void Process::wait_exit() {
  if (!running_) return;
  if (waitpid(pid_, &status_, 0) < 0) status_ = 0;
  running_ = false;
}

bool HostCommandResult::ok() const { return finished && WIFEXITED(status) && WEXITSTATUS(status) == 0; }

HostCommandResult run_on_host(const HostAccess& host, const std::string& line, double timeout_s) {
  HostCommandResult result;
  auto [read_end, write_end] = make_pipe();
  const std::vector<std::string> argv =
      host.local() ? std::vector<std::string>{"/bin/sh", "-c", line} : host.wrap_shell(line);
  pid_t pid = -1;
  try {
    pid = spawn(argv, write_end.get(), write_end.get());
  } catch (const std::exception& e) {
    result.output = e.what();
    return result;
  }
  write_end.reset();
  const double deadline = steady_now_s() + timeout_s;
  while (steady_now_s() < deadline) {
    pollfd p{read_end.get(), POLLIN, 0};
    if (poll(&p, 1, 20) > 0) {
      char chunk[1024];
      const ssize_t n = read(read_end.get(), chunk, sizeof chunk);
      if (n > 0) {
        result.output.append(chunk, static_cast<std::size_t>(n));
        continue;
      }
      read_end.reset();
      break;
    }
  }
  while (steady_now_s() < deadline) {
    if (waitpid(pid, &result.status, WNOHANG) == pid) {
      result.finished = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (!result.finished) {
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
  }
  while (!result.output.empty() && result.output.back() == '\n') result.output.pop_back();
  return result;
}

std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exit code " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("signal ") + strsignal(WTERMSIG(status));
  return "status " + std::to_string(status);
}

}  // namespace swarm
