// The live view's server: what its page reads, from a recording that grows.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "deploy/inproc_driver.hpp"
#include "deploy/view/view_server.hpp"
#include "idl/proto/scenario_loader.hpp"
#include "tests/unit/test_files.hpp"
// After Eigen: httplib brings <resolv.h>, whose macro _res breaks Eigen's headers.
#include <httplib.h>

namespace swarm {
namespace {

using test::temp_path;

/// The server-sent events of /api/stream until `until` has appeared (or 10 s).
std::string read_stream(int port, const std::string& until) {
  httplib::Client client("127.0.0.1", port);
  client.set_read_timeout(10, 0);
  std::string text;
  client.Get("/api/stream?from=0", [&](const char* data, std::size_t n) {
    text.append(data, n);
    return text.find(until) == std::string::npos;
  });
  return text;
}

TEST(ViewServer, StreamsTheHeaderTheStepsAndTheSummaryOfARecordingAsItIsWritten) {
  const std::string path = temp_path("run.pb");
  std::filesystem::remove(path);
  ViewOptions options;
  options.recording_path = path;  // does not exist yet
  std::vector<int> killed;
  options.kill = [&](int id) {
    killed.push_back(id);
    return std::string("killing ") + std::to_string(id);
  };
  const ViewServer view(options);
  ASSERT_GT(view.port(), 0);
  EXPECT_EQ(view.url(), "http://127.0.0.1:" + std::to_string(view.port()) + "/");

  const MissionConfig mission = default_scenario({"field { width: 12 height: 10 } robots { count: 3 }"});
  const RunSummary s = test::record_run(mission, path);

  const std::string text = read_stream(view.port(), "event: summary");
  ASSERT_NE(text.find("event: header"), std::string::npos) << text.substr(0, 300);
  ASSERT_NE(text.find("event: summary"), std::string::npos);
  // Every step frame arrived, in order, in one or more "steps" events.
  std::vector<int> steps;
  for (std::size_t at = text.find("event: steps\ndata: "); at != std::string::npos;
       at = text.find("event: steps\ndata: ", at + 1)) {
    const auto begin = at + std::string("event: steps\ndata: ").size();
    for (const auto& frame : nlohmann::json::parse(text.substr(begin, text.find('\n', begin) - begin))) {
      steps.push_back(frame.at("step").get<int>());
      EXPECT_EQ(frame.at("robots").size(), 3u);
    }
  }
  ASSERT_EQ(steps.size(), static_cast<std::size_t>(s.steps) + 1);
  for (std::size_t i = 0; i < steps.size(); ++i) EXPECT_EQ(steps[i], static_cast<int>(i));
  // The summary is one data line of JSON, the run's.
  const auto at = text.find("event: summary\ndata: ") + std::string("event: summary\ndata: ").size();
  const auto summary = nlohmann::json::parse(text.substr(at, text.find('\n', at) - at));
  EXPECT_EQ(summary.at("steps"), s.steps);
  EXPECT_EQ(summary.at("covered_cells"), s.covered_cells);

  httplib::Client client("127.0.0.1", view.port());
  const auto page = client.Get("/");
  ASSERT_TRUE(page);
  EXPECT_NE(page->body.find("<canvas id=\"field\""), std::string::npos);
  const auto script = client.Get("/view.js");
  ASSERT_TRUE(script);
  EXPECT_NE(script->body.find("EventSource"), std::string::npos);
  const auto status = client.Get("/api/status");
  ASSERT_TRUE(status);
  const auto st = nlohmann::json::parse(status->body);
  EXPECT_EQ(st.at("finished"), true);
  EXPECT_EQ(st.at("steps"), s.steps + 1);
  const httplib::Headers from_page{{"X-Swarm-View", "1"}};
  const auto forged = client.Post("/api/kill?robot=2", "", "text/plain");  // without the page's header
  ASSERT_TRUE(forged);
  EXPECT_EQ(forged->status, 403);
  EXPECT_TRUE(killed.empty());
  const auto kill = client.Post("/api/kill?robot=2", from_page, "", "text/plain");
  ASSERT_TRUE(kill);
  EXPECT_EQ(kill->status, 200);
  EXPECT_EQ(killed, std::vector<int>{2});
  const auto bad = client.Post("/api/kill?robot=two", from_page, "", "text/plain");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400);
  const auto bad_from = client.Get("/api/stream?from=x");
  ASSERT_TRUE(bad_from);
  EXPECT_EQ(bad_from->status, 400);
  // A page whose name was rebound to this address names its own host: refused.
  const auto rebound = client.Get("/api/status", httplib::Headers{{"Host", "evil.example:8765"}});
  ASSERT_TRUE(rebound);
  EXPECT_EQ(rebound->status, 403);
  // A stream from frame 5 on starts there.
  httplib::Client later("127.0.0.1", view.port());
  later.set_read_timeout(10, 0);
  std::string tail;
  later.Get("/api/stream?from=5", [&](const char* data, std::size_t n) {
    tail.append(data, n);
    return tail.find("event: summary") == std::string::npos;
  });
  const auto first = tail.find("event: steps\ndata: [") + std::string("event: steps\ndata: [").size();
  EXPECT_EQ(nlohmann::json::parse(tail.substr(first, tail.find("},{", first) + 1 - first)).at("step"), 5);
  std::filesystem::remove(path);
}

TEST(ViewServer, WithoutAKillHandlerTheKillIsRefusedAndATakenPortIsAnError) {
  ViewOptions options;
  options.recording_path = temp_path("none.pb");
  const ViewServer view(options);
  httplib::Client client("127.0.0.1", view.port());
  const auto kill = client.Post("/api/kill?robot=1", httplib::Headers{{"X-Swarm-View", "1"}}, "", "text/plain");
  ASSERT_TRUE(kill);
  EXPECT_EQ(kill->status, 501);
  options.port = view.port();
  EXPECT_THROW(ViewServer{options}, std::runtime_error);
}

}  // namespace
}  // namespace swarm
