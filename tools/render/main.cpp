// swarm_render: pictures, a contact sheet, plots and a video of a recorded run
// (swarm_launch --record), or the recording served to the live view (--replay).
#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <thread>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <set>
#include <sstream>

#include "deploy/view/view_server.hpp"
#include "tools/render/core/picture.hpp"
#include "tools/render/core/plot.hpp"
#include "tools/render/core/run_plots.hpp"
#include "common/exit_codes.hpp"

namespace {

namespace fs = std::filesystem;
using swarm::Step;

/// "0,500,1000,end" -> steps ("end": the last recorded one).
/// @throws CLI::ValidationError naming the bad item.
std::vector<Step> parse_steps(const std::string& text, Step last) {
  std::vector<Step> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item == "end") {
      out.push_back(last);
      continue;
    }
    if (item.empty() || item.size() > 9 || !std::all_of(item.begin(), item.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      throw CLI::ValidationError("--steps", "'" + item + "' is not a step number or 'end' (e.g. --steps 0,500,end)");
    }
    out.push_back(static_cast<Step>(std::stoul(item)));
  }
  return out;
}

/// The index of the last recorded step at or before `step` (recordings of --record-every
/// hold every K-th step).
std::size_t index_at(const swarm::Recording& rec, Step step) {
  const auto after = std::upper_bound(rec.steps.begin(), rec.steps.end(), step,
                                      [](Step s, const swarm::RecordedStep& r) { return s < r.step; });
  return after == rec.steps.begin() ? 0 : static_cast<std::size_t>(after - rec.steps.begin() - 1);
}

/// The recorded indices of --every N: for each multiple of N up to the last step, the
/// last recorded step at or before it (one pass over the recording).
std::set<std::size_t> every_n(const swarm::Recording& rec, Step n) {
  std::set<std::size_t> out;
  for (std::size_t i = 0; i < rec.steps.size(); ++i) {
    const std::uint64_t from = rec.steps[i].step;
    const std::uint64_t to = i + 1 < rec.steps.size() ? rec.steps[i + 1].step : from + 1;  // exclusive
    const std::uint64_t multiple = (from + n - 1) / n * n;  // the first multiple at or after `from`
    if (multiple < to) out.insert(i);
  }
  return out;
}

/// Runs `argv` (no shell) and waits. @returns its exit status, or -1 if it cannot start.
int run_program(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  if (posix_spawnp(&pid, args[0], nullptr, nullptr, args.data(), environ) != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// Removes a folder when it goes out of scope (the video's frames, also on an error).
struct RemoveDirectory {
  fs::path path;
  ~RemoveDirectory() {
    std::error_code ec;
    if (!path.empty()) fs::remove_all(path, ec);
  }
};

std::string step_name(Step step) {
  char text[32];
  std::snprintf(text, sizeof text, "step_%06u", step);
  return text;
}

bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (!dir.empty() && ::access((fs::path(dir) / program).c_str(), X_OK) == 0) return true;
  }
  return false;
}

std::atomic<bool> g_interrupted{false};  // only for the signal handler

void on_signal(int) { g_interrupted = true; }

/// Serves `path` to the live view until Ctrl-C. @returns the exit code.
int serve_replay(const std::string& path, const std::string& host, int port) {
  const swarm::Recording rec = swarm::read_recording(path);  // refuses what is not a recording
  if (!rec.warning.empty()) spdlog::warn("{}", rec.warning);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const swarm::ViewServer view(swarm::ViewOptions{host, port, path, true, {}});
  std::cerr << "replay of " << path << " (" << rec.steps.size() << " frames): " << view.url() << "  (Ctrl-C ends)"
            << std::endl;
  while (!g_interrupted) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"swarm_render: pictures, contact sheet, plots and video of a recorded run (swarm_launch --record)"};
  std::string recording_path;
  std::string out_dir;
  std::string steps_text;
  Step every = 0;
  std::vector<std::string> formats{"png", "svg"};
  int size_px = 600;
  bool no_sheet = false;
  bool no_plots = false;
  std::string video = "auto";
  int fps = 20;
  int video_frames = 150;
  std::string bench_json;
  bool replay = false;
  int http_port = 8765;
  std::string http_host = "127.0.0.1";
  app.add_option("recording", recording_path, "the recording (swarm_launch --record FILE)")->check(CLI::ExistingFile);
  app.add_option("--out", out_dir, "folder for the pictures (created if needed); with --bench-plot, the plot's file");
  app.add_flag("--replay", replay, "serve the recording to the live view's page (play, pause, seek) at "
                                   "http://127.0.0.1:8765/ until Ctrl-C");
  app.add_option("--http", http_port, "port of --replay (0: any free one, printed)")->check(CLI::Range(0, 65535));
  app.add_option("--http-host", http_host, "address --replay listens on (default loopback only)");
  app.add_option("--bench-plot", bench_json, "plot a table of scripts/bench instead (its JSON, e.g. out/bench_E1.json) "
                                             "into the file --out (.png or .svg)")
      ->check(CLI::ExistingFile)
      ->excludes("recording");
  app.add_option("--steps", steps_text, "pictures of these steps, e.g. 0,500,1000,end (a step not recorded: the last "
                                        "recorded before it); default: the contact sheet's four");
  app.add_option("--every", every, "a picture every N steps")->check(CLI::PositiveNumber);
  app.add_option("--format", formats, "picture formats: png, svg or both")->check(CLI::IsMember({"png", "svg"}))->delimiter(',');
  app.add_option("--size", size_px, "pixels of the field's longer side")->check(CLI::Range(50, 8000));
  app.add_flag("--no-sheet", no_sheet, "no contact sheet (sheet.png: 4 moments like the paper's Fig. 5)");
  app.add_flag("--no-plots", no_plots, "no plots (coverage.png: coverage against step; visits.png: histogram)");
  app.add_option("--video", video, "run.mp4 or run.gif through ffmpeg: mp4, gif, none, or auto (mp4 when ffmpeg is "
                                   "installed)")
      ->check(CLI::IsMember({"auto", "mp4", "gif", "none"}));
  app.add_option("--fps", fps, "video frames per second")->check(CLI::Range(1, 120));
  app.add_option("--video-frames", video_frames, "at most this many video frames, spread over the run")
      ->check(CLI::Range(2, 100000));
  CLI11_PARSE(app, argc, argv);
  spdlog::set_default_logger(spdlog::stderr_color_mt("render"));

  try {
    if (!bench_json.empty()) {
      swarm::render::write_bench_plot(bench_json, out_dir);
      std::cout << "wrote " << out_dir << "\n";
      return 0;
    }
    if (recording_path.empty()) {
      spdlog::error("give a recording (swarm_render RUN.pb --out DIR) or --bench-plot JSON");
      return swarm::kExitBadInput;
    }
    if (replay) return serve_replay(recording_path, http_host, http_port);
    if (out_dir.empty()) {
      spdlog::error("--out DIR is needed: the folder for the pictures");
      return swarm::kExitBadInput;
    }
    const swarm::Recording rec = swarm::read_recording(recording_path);
    if (!rec.warning.empty()) spdlog::warn("{}", rec.warning);
    if (rec.steps.empty()) {
      spdlog::error("{}: no step recorded", recording_path);
      return swarm::kExitError;
    }
    fs::create_directories(out_dir);
    const Step last = rec.steps.back().step;
    const swarm::render::FieldView view = swarm::render::view_for(rec.header, size_px);
    const swarm::render::FieldView panel = swarm::render::view_for(rec.header, std::max(50, size_px * 2 / 3));

    // What to draw at which recorded index.
    std::set<std::size_t> picture_at;
    for (Step s : steps_text.empty() ? std::vector<Step>{} : parse_steps(steps_text, last)) picture_at.insert(index_at(rec, s));
    if (every > 0) picture_at.merge(every_n(rec, every));
    const std::vector<Step> sheet_steps{0, last / 3, static_cast<Step>(2ULL * last / 3), last};
    if (steps_text.empty() && every == 0) {
      for (Step s : sheet_steps) picture_at.insert(index_at(rec, s));
    }
    std::set<std::size_t> sheet_at;
    if (!no_sheet) {
      for (Step s : sheet_steps) sheet_at.insert(index_at(rec, s));
    }
    const bool want_video = video == "mp4" || video == "gif" || (video == "auto" && on_path("ffmpeg"));
    if ((video == "mp4" || video == "gif") && !on_path("ffmpeg")) {
      spdlog::error("--video {}: ffmpeg is not installed (apt-get install ffmpeg)", video);
      return swarm::kExitBadInput;
    }
    const std::string video_ext = video == "gif" ? "gif" : "mp4";
    std::set<std::size_t> frame_at;
    if (want_video) {
      const auto n = std::min<std::size_t>(static_cast<std::size_t>(video_frames), rec.steps.size());
      for (std::size_t f = 0; f < n; ++f) frame_at.insert(f * (rec.steps.size() - 1) / std::max<std::size_t>(1, n - 1));
    }
    const fs::path frames_dir = fs::path(out_dir) / ".frames";
    const RemoveDirectory remove_frames{want_video ? frames_dir : fs::path()};
    if (want_video) fs::create_directories(frames_dir);

    swarm::ReplayState state(rec.header);
    swarm::render::Trails trails;
    std::vector<swarm::render::Moment> moments;
    int frame_number = 0;
    int pictures = 0;
    for (std::size_t i = 0; i < rec.steps.size(); ++i) {
      state.apply(rec.steps[i]);
      trails.add(rec.steps[i]);
      if (picture_at.count(i)) {
        for (const auto& f : formats) {
          const std::string path = (fs::path(out_dir) / (step_name(rec.steps[i].step) + "." + f)).string();
          swarm::render::write_picture(path, view, rec.header, state, trails);
          ++pictures;
        }
      }
      if (sheet_at.count(i)) moments.push_back(swarm::render::Moment{state, trails});
      if (frame_at.count(i)) {
        char name[32];
        std::snprintf(name, sizeof name, "frame_%05d.png", frame_number++);
        swarm::render::write_picture((frames_dir / name).string(), panel, rec.header, state, trails);
      }
    }
    std::cout << "wrote " << pictures << " pictures of " << picture_at.size() << " steps into " << out_dir << "\n";
    if (!moments.empty()) {
      for (const auto& f : formats) {
        swarm::render::write_contact_sheet((fs::path(out_dir) / ("sheet." + f)).string(), panel, rec.header, moments);
      }
      std::cout << "wrote the contact sheet of steps";
      for (const auto& m : moments) std::cout << " " << m.state.current()->step;
      std::cout << "\n";
    }
    if (!no_plots) {
      for (const auto& f : formats) swarm::render::write_run_plots(rec, out_dir, f);
      std::cout << "wrote coverage." << formats.front() << " and visits." << formats.front() << "\n";
    }
    const bool same = swarm::render::report_against_summary(rec, state, std::cout);
    if (want_video) {
      const std::string out = (fs::path(out_dir) / ("run." + video_ext)).string();
      // Even frame sizes for yuv420p (H.264); a palette for a GIF.
      std::vector<std::string> command{"ffmpeg", "-loglevel", "error", "-y", "-framerate", std::to_string(fps), "-i",
                                       (frames_dir / "frame_%05d.png").string(), "-vf"};
      if (video_ext == "gif") {
        command.insert(command.end(), {"split[a][b];[a]palettegen[p];[b][p]paletteuse", out});
      } else {
        command.insert(command.end(), {"pad=ceil(iw/2)*2:ceil(ih/2)*2", "-pix_fmt", "yuv420p", out});
      }
      const int rc = run_program(command);
      if (rc != 0) {
        spdlog::error("ffmpeg failed (exit {}) making {}", rc, out);
        return swarm::kExitError;
      }
      std::cout << "wrote " << out << " (" << frame_number << " frames at " << fps << " fps)\n";
    }
    if (!same) {
      spdlog::error("{}: the metrics rebuilt from the frames differ from the recorded summary", recording_path);
      return swarm::kExitError;
    }
    return 0;
  } catch (const swarm::RecordingError& e) {
    spdlog::error("{}", e.what());
    return swarm::kExitBadInput;
  } catch (const std::invalid_argument& e) {
    spdlog::error("{}", e.what());
    return swarm::kExitBadInput;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return swarm::kExitError;
  }
}
