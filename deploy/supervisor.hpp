#pragma once
/// The processes of one mission, local or on other hosts, found by their role:
/// starts, signals, reaps and stops them, reads the world's progress and prints
/// remote logs with the host's name in front.
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "deploy/process.hpp"

namespace swarm {

class Supervisor {
 public:
  /// `on_stdout_line(process, line)`: a line a captured stdout wrote (the
  /// world's progress).
  explicit Supervisor(std::function<void(Process&, const std::string&)> on_stdout_line);
  ~Supervisor();
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  /// Starts a process in `role` (replacing an ended one of that role). @throws
  /// std::runtime_error if it cannot be started, or, on a remote host, if it
  /// does not report its pid there.
  Process& start(Role role, const HostAccess& host, const std::vector<std::string>& command, bool capture_stdout);
  /// The process of `role`; nullptr if none was started.
  Process* find(const Role& role);
  std::vector<std::unique_ptr<Process>>& processes() { return processes_; }

  /// Waits up to `timeout` for output, reads it, and hands out whole lines:
  /// captured stdout to the callback, logs to stderr as "[host] role: line".
  void pump(std::chrono::milliseconds timeout);
  /// Reaps ended processes; @returns those that ended just now.
  std::vector<Process*> reap();
  /// Whether a process runs (of those `which` picks; all when unset).
  bool any_running(const std::function<bool(const Process&)>& which = nullptr) const;
  /// Waits up to `grace` for every process to end by itself, reading its
  /// output.
  void await_end(std::chrono::milliseconds grace, const std::function<bool(const Process&)>& which = nullptr);
  /// SIGTERM (and SIGCONT, for a stopped one), then SIGKILL after `grace`, and
  /// reap.
  void stop_all(std::chrono::milliseconds grace);

 private:
  struct Buffers {
    std::string stdout_text;
    std::string log_text;
  };
  void read_from(Process& p, int fd, std::string& buffer, bool is_log);

  std::function<void(Process&, const std::string&)> on_stdout_line_;
  std::vector<std::unique_ptr<Process>> processes_;
  std::vector<Buffers> buffers_;  // beside processes_
};

}  // namespace swarm
