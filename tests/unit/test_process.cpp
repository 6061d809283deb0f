// The launcher's process layer: a host reached through a command prefix (here
// `sh -c`, which runs the line on this host, as `ip netns exec NS sh -c` or ssh
// would elsewhere).
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <string>
#include <vector>

#include "deploy/process.hpp"
#include "deploy/supervisor.hpp"

namespace swarm {
namespace {

HostAccess shell_host() {
  HostAccess host;
  host.name = "shellhost";
  host.prefix = {"sh", "-c"};
  host.bin_dir = "/bin";
  return host;
}

TEST(Process, ShellQuoteSurvivesTheShell) {
  EXPECT_EQ(shell_quote("plain"), "'plain'");
  EXPECT_EQ(shell_quote("it's"), "'it'\\''s'");
  // Round trip through a real shell: printf prints the word exactly.
  HostAccess host = shell_host();
  const std::string tricky = "a b'c\"$HOME;`x`";
  Process p(Role::agent(0), host, {"printf", "%s", tricky}, true);
  ASSERT_TRUE(p.remote_pid().has_value());
  std::string out;
  char buf[256];
  ssize_t n;
  while ((n = read(p.stdout_fd(), buf, sizeof buf)) > 0) out.append(buf, static_cast<std::size_t>(n));
  p.wait_exit();
  EXPECT_EQ(out, tricky);
  EXPECT_TRUE(p.exited_with(0));
}

TEST(Process, RemoteProcessIsSignalledThroughItsHost) {
  Process p(Role::agent(3), shell_host(), {"sleep", "30"}, false);
  const auto pid = p.remote_pid();
  ASSERT_TRUE(pid.has_value());
  // The shell execs the command: the pid it said is the process that runs.
  EXPECT_EQ(*pid, p.pid());
  EXPECT_TRUE(p.signal(SIGKILL));
  p.wait_exit();
  EXPECT_TRUE(p.killed_by(SIGKILL));
  EXPECT_NE(p.label().find("swarm_agent 3 on shellhost"), std::string::npos);
}

TEST(Supervisor, RemoteLogsAndStdoutLines) {
  std::vector<std::string> lines;
  Supervisor s([&lines](Process&, const std::string& line) { lines.push_back(line); });
  s.start(Role::world(), shell_host(), {"sh", "-c", "echo progress 1 2.0 3; echo to-the-log >&2"}, true);
  ASSERT_NE(s.find(Role::world()), nullptr);
  EXPECT_EQ(s.find(Role::agent(0)), nullptr);
  s.await_end(std::chrono::seconds(5));
  EXPECT_FALSE(s.any_running());
  EXPECT_EQ(lines, std::vector<std::string>{"progress 1 2.0 3"});
}

TEST(Supervisor, HostThatCannotStartTheBinaryIsAClearError) {
  Supervisor s(nullptr);
  HostAccess host = shell_host();
  host.prefix = {"sh", "-c", "echo no route to host >&2; exit 255", "ignored"};
  try {
    s.start(Role::agent(1), host, {"/nonexistent/swarm_agent"}, false);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("did not start on host shellhost"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no route to host"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace swarm
