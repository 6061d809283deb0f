#include "deploy/view/view_server.hpp"

#include <spdlog/spdlog.h>

#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "deploy/view/view_assets.hpp"
// After Eigen (through view_server.hpp): httplib brings <resolv.h>, whose macro _res
// breaks Eigen's headers.
#include <httplib.h>

namespace swarm {
namespace {

using Json = nlohmann::json;

/// How often the recording is read for new frames (the page gets at most this many
/// updates per second, 20).
constexpr auto kTailPeriod = std::chrono::milliseconds(50);
/// A stream with nothing new sends a comment this often (a closed page is noticed).
constexpr auto kHeartbeat = std::chrono::milliseconds(1000);

/// Rounds to 1 mm / 1 mrad: the page draws pixels, the file keeps the full values.
double r3(double v) { return std::round(v * 1000.0) / 1000.0; }

/// The header a kill request must carry (the page sends it).
constexpr const char* kKillHeader = "X-Swarm-View";

/// Frames in one "steps" event at most (a replay's first batch is sent in parts).
constexpr std::size_t kMaxBatch = 500;
/// Worker threads: each open page holds one for its stream.
constexpr std::size_t kWorkers = 32;

/// One server-sent event; every line of `data` gets its "data: " prefix.
std::string sse(const char* event, const std::string& data) {
  std::string out = std::string("event: ") + event + "\n";
  std::size_t from = 0;
  for (;;) {
    const auto end = data.find('\n', from);
    out += "data: " + data.substr(from, end == std::string::npos ? std::string::npos : end - from) + "\n";
    if (end == std::string::npos) break;
    from = end + 1;
  }
  return out + "\n";
}

/// A JSON reply {"ok": ..., "message": ...} of the kill route.
void reply(httplib::Response& res, int status, bool ok, const std::string& message) {
  res.status = status;
  res.set_content(Json{{"ok", ok}, {"message", message}}.dump(), "application/json");
}

/// The host part of a Host header ("127.0.0.1:8765" -> "127.0.0.1", "[::1]:80" -> "::1").
std::string host_of(const std::string& header) {
  if (!header.empty() && header.front() == '[') return header.substr(1, header.find(']') - 1);
  return header.substr(0, header.find(':'));
}

}  // namespace

TemporaryRecording::TemporaryRecording(const std::string& prefix) {
  std::string pattern = (std::filesystem::temp_directory_path() / (prefix + "XXXXXX")).string();
  if (!::mkdtemp(pattern.data())) {
    throw std::runtime_error("live view: cannot make a folder for the recording in " +
                             std::filesystem::temp_directory_path().string() + ": " + std::strerror(errno));
  }
  dir_ = pattern;
  path_ = (std::filesystem::path(dir_) / "run.pb").string();
}

TemporaryRecording::~TemporaryRecording() {
  std::error_code ec;
  std::filesystem::remove_all(dir_, ec);
}

std::string header_json(const RecordingHeader& h) {
  Json obstacles = Json::array();
  for (const auto& o : h.obstacles) {
    Json vertices = Json::array();
    for (const Vec2& v : o.shape.vertices) vertices.push_back({r3(v.x()), r3(v.y())});
    obstacles.push_back({{"id", o.id},
                         {"circle", o.shape.kind == Shape::Kind::kCircle},
                         {"centre", {r3(o.shape.centre.x()), r3(o.shape.centre.y())}},
                         {"radius", o.shape.radius},
                         {"vertices", vertices},
                         {"moving", o.moving}});
  }
  Json targets = Json::array();
  for (const auto& t : h.targets) targets.push_back({{"id", t.id}, {"body_radius", t.body_radius}});
  return Json{{"scenario", h.scenario},
              {"controller", h.controller},
              {"seed", h.seed},
              {"field", {h.field_width, h.field_height}},
              {"cell_length", h.cell_length},
              {"cols", h.cols},
              {"rows", h.rows},
              {"sensing_range", h.sensing_range},
              {"body_radius", h.body_radius},
              {"robots", h.robots},
              {"obstacles", obstacles},
              {"targets", targets},
              {"ring_radius", h.ring_radius},
              {"blocked", h.blocked_cells},
              {"free_cells", h.free_cells},
              {"every", h.every},
              {"max_steps", h.max_steps},
              {"mission_args", h.mission_args}}
      .dump();
}

std::string step_json(const RecordedStep& s) {
  Json robots = Json::array();
  for (const auto& r : s.robots) {
    robots.push_back({r3(r.pose.position.x()), r3(r.pose.position.y()), r3(r.pose.heading), static_cast<int>(r.mode),
                      r.alive ? 1 : 0});
  }
  Json flat_targets = Json::array();
  for (const Vec2& t : s.targets) flat_targets.insert(flat_targets.end(), {r3(t.x()), r3(t.y())});
  Json flat_obstacles = Json::array();
  for (const Vec2& o : s.obstacles) flat_obstacles.insert(flat_obstacles.end(), {r3(o.x()), r3(o.y())});
  Json events = Json::array();
  for (const auto& e : s.events) {
    events.push_back({{"kind", event_kind_name(e.kind)}, {"step", e.step}, {"robot", e.robot}, {"other", e.other},
                      {"text", e.text}});
  }
  Json j{{"step", s.step},     {"robots", robots},  {"visits", s.visits}, {"targets", flat_targets},
         {"obstacles", flat_obstacles}, {"events", events}, {"covered", s.covered_cells}};
  if (!s.owner_runs.empty()) j["owner_runs"] = s.owner_runs;  // owner, count, owner, count, ...
  return j.dump();
}

ViewServer::ViewServer(ViewOptions options) : options_(std::move(options)), server_(std::make_unique<httplib::Server>()) {
  server_->new_task_queue = [] { return new httplib::ThreadPool(kWorkers); };
  install_routes();
  // SO_REUSEADDR only: httplib's default also sets SO_REUSEPORT, with which a second
  // server on a taken port would bind too and share its connections.
  server_->set_socket_options([](int sock) {
    const int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  port_ = options_.port == 0 ? server_->bind_to_any_port(options_.host)
                             : (server_->bind_to_port(options_.host, options_.port) ? options_.port : -1);
  if (port_ <= 0) {
    throw std::runtime_error("live view: cannot listen on " + options_.host + ":" + std::to_string(options_.port) +
                             " (port taken? try another with the port option, or 0 for any)");
  }
  tail_thread_ = std::thread([this] { tail_loop(); });
  http_thread_ = std::thread([this] { server_->listen_after_bind(); });
  // stop() before the listening loop runs would not end it: wait until it does.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!server_->is_running() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

ViewServer::~ViewServer() {
  {
    std::lock_guard lock(mutex_);  // a stream between its check and its wait would miss the wake-up
    stopping_ = true;
  }
  changed_.notify_all();
  server_->stop();
  if (http_thread_.joinable()) http_thread_.join();
  if (tail_thread_.joinable()) tail_thread_.join();
}

std::string ViewServer::url() const { return "http://" + options_.host + ":" + std::to_string(port_) + "/"; }

std::size_t ViewServer::steps_read() const {
  std::lock_guard lock(mutex_);
  return steps_.size();
}

void ViewServer::tail_loop() {
  RecordingTail tail(options_.recording_path);
  Recording rec;
  std::size_t converted = 0;
  bool header_done = false;
  bool summary_done = false;
  while (!stopping_) {
    std::string problem;
    try {
      tail.poll(rec);
    } catch (const std::exception& e) {  // a foreign file, or one too big to hold
      problem = e.what();
    }
    // JSON outside the lock: the streams go on meanwhile.
    std::vector<std::string> fresh;
    for (; converted < rec.steps.size(); ++converted) fresh.push_back(step_json(rec.steps[converted]));
    std::string header;
    if (!header_done && tail.header_read()) header = header_json(rec.header);
    std::string summary;
    if (!summary_done && rec.summary_json) {
      try {
        summary = Json::parse(*rec.summary_json).dump();  // one line, for one "data:" line
      } catch (const Json::exception& e) {
        summary = "{}";
        problem = std::string("the recorded summary is not JSON: ") + e.what();
      }
    }
    if (problem.empty()) problem = rec.warning;
    {
      std::lock_guard lock(mutex_);
      if (!header.empty()) header_ = header;
      steps_.insert(steps_.end(), std::make_move_iterator(fresh.begin()), std::make_move_iterator(fresh.end()));
      if (!summary.empty()) summary_ = summary;
      if (!problem.empty() && warning_ != problem) {
        warning_ = problem;
        spdlog::warn("live view: {}", warning_);
      }
    }
    header_done = header_done || !header.empty();
    summary_done = summary_done || !summary.empty();
    changed_.notify_all();
    // Frames are kept as JSON only: the recording's own steps would be a second copy.
    if (!rec.steps.empty()) rec.steps.erase(rec.steps.begin(), rec.steps.end() - 1);
    converted = rec.steps.size();
    std::this_thread::sleep_for(kTailPeriod);
  }
}

void ViewServer::install_routes() {
  // A page of another site, its name rebound to this address (DNS rebinding), names its
  // own host: only the addresses this server answers to are served.
  server_->set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    const std::string host = host_of(req.get_header_value("Host"));
    if (host == "127.0.0.1" || host == "localhost" || host == "::1" || host == options_.host) {
      return httplib::Server::HandlerResponse::Unhandled;
    }
    res.status = 403;
    res.set_content("this live view answers to " + options_.host + " and the loopback names only", "text/plain");
    return httplib::Server::HandlerResponse::Handled;
  });
  server_->Get("/", [](const httplib::Request&, httplib::Response& res) {
    res.set_content(view_assets::kIndexHtml, "text/html; charset=utf-8");
  });
  server_->Get("/view.js", [](const httplib::Request&, httplib::Response& res) {
    res.set_content(view_assets::kViewJs, "application/javascript; charset=utf-8");
  });
  server_->Get("/api/status", [this](const httplib::Request&, httplib::Response& res) {
    std::lock_guard lock(mutex_);
    res.set_content(Json{{"mode", options_.replay ? "replay" : "live"},
                         {"kill", static_cast<bool>(options_.kill)},
                         {"steps", steps_.size()},
                         {"finished", !summary_.empty()},
                         {"warning", warning_}}
                        .dump(),
                    "application/json");
  });
  // The frames from index `from` on, as they come: event "header" first, then "steps"
  // (a JSON array of frames, as many as came since the last), "summary" at the end.
  server_->Get("/api/stream", [this](const httplib::Request& req, httplib::Response& res) {
    std::size_t from = 0;
    if (req.has_param("from")) {
      try {
        from = std::stoul(req.get_param_value("from"));
      } catch (const std::exception&) {
        res.status = 400;
        res.set_content("bad 'from': expected a frame index", "text/plain");
        return;
      }
    }
    res.set_header("Cache-Control", "no-cache");
    auto next = std::make_shared<std::size_t>(from);
    auto header_sent = std::make_shared<bool>(false);
    auto summary_sent = std::make_shared<bool>(false);
    auto warning_sent = std::make_shared<std::string>();
    res.set_chunked_content_provider("text/event-stream", [this, next, header_sent, summary_sent, warning_sent](
                                                              std::size_t, httplib::DataSink& sink) {
      std::unique_lock lock(mutex_);
      changed_.wait_for(lock, kHeartbeat, [&] {
        return stopping_ || (!*header_sent && !header_.empty()) || steps_.size() > *next ||
               (!*summary_sent && !summary_.empty()) || *warning_sent != warning_;
      });
      if (stopping_) return false;
      std::string out;
      if (!*header_sent && !header_.empty()) {
        out += sse("header", Json{{"header", Json::parse(header_)},
                                  {"mode", options_.replay ? "replay" : "live"},
                                  {"kill", static_cast<bool>(options_.kill)}}
                                 .dump());
        *header_sent = true;
      }
      if (*warning_sent != warning_) {
        out += sse("warning", Json(warning_).dump());
        *warning_sent = warning_;
      }
      if (*header_sent && steps_.size() > *next) {
        const std::size_t end = std::min(steps_.size(), *next + kMaxBatch);
        std::string batch = "[";
        for (std::size_t i = *next; i < end; ++i) batch += (i > *next ? "," : "") + steps_[i];
        out += sse("steps", batch + "]");
        *next = end;
      }
      if (*header_sent && !*summary_sent && !summary_.empty() && *next == steps_.size()) {
        out += sse("summary", summary_);
        *summary_sent = true;
      }
      lock.unlock();
      if (out.empty()) out = ": idle\n\n";
      return sink.write(out.data(), out.size());
    });
  });
  server_->Post("/api/kill", [this](const httplib::Request& req, httplib::Response& res) {
    // A custom header: another site's page in the user's browser cannot send it without
    // a CORS preflight, which this server never grants.
    if (req.get_header_value(kKillHeader) != "1") {
      return reply(res, 403, false, std::string("the kill needs the header ") + kKillHeader + ": 1");
    }
    if (!options_.kill) {
      return reply(res, 501, false,
                   "no kill here: this view has no agent processes to kill (swarm_world --http, swarm_render "
                   "--replay, or swarm_launch --view --inproc)");
    }
    int robot = -1;
    try {
      robot = std::stoi(req.get_param_value("robot"));
    } catch (const std::exception&) {
      return reply(res, 400, false, "bad 'robot': expected a robot id");
    }
    reply(res, 200, true, options_.kill(robot));
  });
}

}  // namespace swarm
