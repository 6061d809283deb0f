#include "deploy/supervisor.hpp"

#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <stdexcept>
#include <thread>

namespace swarm {
namespace {

/// How long a remote process has to say its pid (the host's prefix connects
/// first).
constexpr double kRemoteStartTimeoutS = 15.0;

void print_log_line(const Process& p, const std::string& line) {
  std::fprintf(stderr, "[%s] %s: %s\n", p.host().name.c_str(), p.role().name().c_str(), line.c_str());
}

}  // namespace

Supervisor::Supervisor(std::function<void(Process&, const std::string&)> on_stdout_line)
    : on_stdout_line_(std::move(on_stdout_line)) {}

Supervisor::~Supervisor() { stop_all(std::chrono::milliseconds(2000)); }

Process& Supervisor::start(Role role, const HostAccess& host, const std::vector<std::string>& command,
                           bool capture_stdout) {
  auto process = std::make_unique<Process>(role, host, command, capture_stdout);
  if (!host.local()) {
    if (!process->remote_pid(kRemoteStartTimeoutS)) {
      std::string said = process->take_early_log();
      process->signal(SIGKILL);
      throw std::runtime_error(role.name() + " did not start on host " + host.name +
                               (said.empty() ? std::string(" (it said nothing)") : ": " + said));
    }
    const std::string early = process->take_early_log();
    for (std::size_t a = 0, b; (b = early.find('\n', a)) != std::string::npos; a = b + 1) {
      print_log_line(*process, early.substr(a, b - a));
    }
  }
  for (std::size_t i = 0; i < processes_.size(); ++i) {
    if (processes_[i]->role() == role) {
      if (processes_[i]->running()) throw std::logic_error(role.name() + " is still running");
      processes_[i] = std::move(process);
      buffers_[i] = Buffers{};
      return *processes_[i];
    }
  }
  processes_.push_back(std::move(process));
  buffers_.emplace_back();
  return *processes_.back();
}

Process* Supervisor::find(const Role& role) {
  for (auto& p : processes_) {
    if (p->role() == role) return p.get();
  }
  return nullptr;
}

void Supervisor::read_from(Process& p, int fd, std::string& buffer, bool is_log) {
  char chunk[4096];
  const ssize_t n = read(fd, chunk, sizeof chunk);
  if (n <= 0) {
    if (!buffer.empty() && is_log) print_log_line(p, buffer);
    buffer.clear();
    is_log ? p.close_log() : p.close_stdout();
    return;
  }
  buffer.append(chunk, static_cast<std::size_t>(n));
  std::size_t nl;
  while ((nl = buffer.find('\n')) != std::string::npos) {
    const std::string line = buffer.substr(0, nl);
    buffer.erase(0, nl + 1);
    if (is_log) {
      print_log_line(p, line);
    } else if (on_stdout_line_) {
      on_stdout_line_(p, line);
    }
  }
}

void Supervisor::pump(std::chrono::milliseconds timeout) {
  std::vector<pollfd> fds;
  std::vector<std::pair<std::size_t, bool>> owner;  // process index, is its log
  for (std::size_t i = 0; i < processes_.size(); ++i) {
    if (processes_[i]->stdout_fd() >= 0) {
      fds.push_back(pollfd{processes_[i]->stdout_fd(), POLLIN, 0});
      owner.emplace_back(i, false);
    }
    if (processes_[i]->log_fd() >= 0) {
      fds.push_back(pollfd{processes_[i]->log_fd(), POLLIN, 0});
      owner.emplace_back(i, true);
    }
  }
  if (fds.empty()) {
    std::this_thread::sleep_for(timeout);
    return;
  }
  if (poll(fds.data(), fds.size(), static_cast<int>(timeout.count())) <= 0) return;
  for (std::size_t k = 0; k < fds.size(); ++k) {
    if ((fds[k].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
    const auto [i, is_log] = owner[k];
    Process& p = *processes_[i];
    read_from(p, fds[k].fd, is_log ? buffers_[i].log_text : buffers_[i].stdout_text, is_log);
  }
}

std::vector<Process*> Supervisor::reap() {
  std::vector<Process*> ended;
  for (auto& p : processes_) {
    if (p->poll_exit()) ended.push_back(p.get());
  }
  return ended;
}

bool Supervisor::any_running(const std::function<bool(const Process&)>& which) const {
  for (const auto& p : processes_) {
    if (p->running() && (!which || which(*p))) return true;
  }
  return false;
}

void Supervisor::await_end(std::chrono::milliseconds grace, const std::function<bool(const Process&)>& which) {
  const auto deadline = std::chrono::steady_clock::now() + grace;
  while (any_running(which) && std::chrono::steady_clock::now() < deadline) {
    pump(std::chrono::milliseconds(20));
    reap();
  }
}

void Supervisor::stop_all(std::chrono::milliseconds grace) {
  for (auto& p : processes_) {
    if (!p->running()) continue;
    p->signal(SIGTERM);
    p->signal(SIGCONT);  // one stopped on schedule acts on SIGTERM only once it
                         // goes on
  }
  await_end(grace);
  for (auto& p : processes_) {
    if (!p->running()) continue;
    p->signal(SIGKILL);
    // The prefix of a host that cannot be reached any more: end it here.
    if (!p->host().local()) kill(p->pid(), SIGKILL);
    p->wait_exit();
  }
  // What they wrote last.
  for (int i = 0; i < 5; ++i) pump(std::chrono::milliseconds(0));
}

}  // namespace swarm
