// swarm_launch: runs a mission (world + N agent processes over DDS, or --inproc in one
// process) and prints its summary.
#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "deploy/inproc_driver.hpp"
#include "deploy/local_launcher.hpp"
#include "deploy/progress.hpp"
#include "idl/proto/recording.hpp"
#include "idl/proto/mission_options.hpp"

namespace {

std::atomic<bool> g_interrupted{false};  // only for the signal handler

void on_signal(int) { g_interrupted = true; }

/// Folder of this executable (swarm_world and swarm_agent are built beside it).
std::string own_dir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : exe.parent_path().string();
}

enum ExitCode { kOk = 0, kError = 1, kBadInput = 2, kIncomplete = 3, kRunFailed = 4, kInterrupted = 130 };

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"swarm_launch: run a BC swarm mission (world + agents) and print its summary"};
  swarm::MissionOptions mission_options;
  mission_options.add_to(app);
  std::string summary_json;
  std::string processes_json;
  std::string bin_dir = own_dir();
  std::string qos_file;
  std::string log_level = "warn";
  double timeout_s = 1800.0;
  bool inproc = false;
  bool quiet = false;
  std::optional<swarm::Step> kill_world_at;
  std::string record;
  swarm::Step record_every = 1;
  app.add_option("--summary-json", summary_json, "write the run summary as JSON to this file");
  app.add_option("--processes-json", processes_json, "write the PIDs of the world and agent processes to this file");
  app.add_flag("--inproc", inproc, "run agents and world in this process, without DDS (same result)");
  app.add_option("--bin-dir", bin_dir, "folder of swarm_world and swarm_agent (default: beside swarm_launch)")
      ->check(CLI::ExistingDirectory);
  app.add_option("--qos", qos_file, "Fast DDS XML profiles for every child")->check(CLI::ExistingFile);
  app.add_option("--timeout", timeout_s, "fail the run after this many seconds")->check(CLI::PositiveNumber);
  app.add_option("--log-level", log_level, "log level of the children: trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  app.add_flag("-q,--quiet", quiet, "no progress bar");
  app.add_option("--kill-world", kill_world_at,
                 "SIGKILL the world at STEP and restart it from its checkpoint (swarm_world --resume); with "
                 "--inproc nothing happens (the run is the same)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--record", record,
                 "record the run to this file as it goes (poses, modes, visits, events, summary; swarm_render "
                 "draws it)");
  app.add_option("--record-every", record_every, "a step frame of the recording every this many steps")
      ->check(CLI::Range(swarm::Step{1}, swarm::Step{100000}));
  CLI11_PARSE(app, argc, argv);
  spdlog::set_default_logger(spdlog::stderr_color_mt("launch"));

  swarm::MissionConfig mission;
  try {
    mission = mission_options.load();
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return kBadInput;
  }
  if (!inproc && qos_file.empty() && mission.robots.count > 119) {
    spdlog::error("--robots {}: a multi-process run on one host takes at most 119 agents with the default QoS "
                  "profile (fixed RTPS participant ids 1..119); use --inproc or --qos with another discovery setup",
                  mission.robots.count);
    return kBadInput;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  try {
    swarm::ProgressBar bar(!quiet, mission.robots.count, mission.termination.max_steps);
    auto progress = [&bar](swarm::Step k, double pct, int live) { bar.update(k, pct, live); };
    std::string json_text;  // the summary JSON as the driver wrote it
    swarm::RunSummary summary;
    if (inproc) {
      std::unique_ptr<swarm::RunRecorder> recorder;
      swarm::StepObserver observe;
      if (!record.empty()) {
        const swarm::WorldSim start(mission);
        recorder = std::make_unique<swarm::RunRecorder>(record, start, record_every, mission_options.args_text());
        observe = [&recorder](const swarm::WorldSim& world, const auto& commands) { recorder->record(world, commands); };
      }
      summary = swarm::run_inproc(mission, progress, observe);
      if (recorder) recorder->finish(summary);  // the last step is written: the run is done
      json_text = swarm::to_json(summary) + "\n";
    } else {
      swarm::LocalLaunchPlan plan;
      plan.bin_dir = bin_dir;
      plan.mission_args = mission_options.to_args();
      plan.robots = mission.robots.count;
      plan.domain = mission.lockstep.domain_id;
      plan.timeout_s = timeout_s;
      plan.kills = mission.failures;
      for (const auto& r : mission.restarts) plan.restarts.push_back(swarm::RestartSpec{r.robot, static_cast<int>(mission.rejoin_step(r))});
      plan.kill_world_at = kill_world_at;
      plan.child_args = {"--log-level", log_level};
      if (!record.empty()) {
        plan.world_args = {"--record", record, "--record-every", std::to_string(record_every)};
      }
      if (!qos_file.empty()) plan.child_args.insert(plan.child_args.end(), {"--qos", qos_file});
      const auto result = swarm::launch_local(plan, progress, g_interrupted);
      bar.finish();
      if (!result.failure.empty()) {
        spdlog::error("run failed: {}", result.failure);
        return result.interrupted ? kInterrupted : kRunFailed;
      }
      summary = swarm::summary_from_json(*result.summary_json);
      // Detection latency: from our SIGKILL to the world seeing the agent's lease expire.
      for (const auto& [robot, killed] : result.killed_at_s) {
        const auto lost = summary.liveliness_lost_at_s.find(robot);
        if (lost != summary.liveliness_lost_at_s.end()) summary.detection_latency_s[robot] = lost->second - killed;
      }
      json_text = swarm::to_json(summary) + "\n";
      if (!processes_json.empty()) {
        std::ofstream out(processes_json);
        out << nlohmann::json{{"world_pid", result.world_pid}, {"agent_pids", result.agent_pids}}.dump() << '\n';
      }
    }
    bar.finish();
    std::cout << "Summary (" << summary.driver << ")\n" << swarm::to_table(summary);
    if (!summary_json.empty()) {
      std::ofstream out(summary_json);
      out << json_text;
      if (!out) {
        spdlog::error("cannot write the summary to {}", summary_json);
        return kError;
      }
    }
    if (mission.termination.require_full_coverage && !summary.full_coverage) {
      spdlog::error("run failed: coverage {:.2f}% after {} steps (the scenario requires full coverage)",
                    summary.coverage_pct, summary.steps);
      return kIncomplete;
    }
    if (mission.trapping.enabled && mission.trapping.hold_steps > 0 && !summary.time_to_trap) {
      spdlog::error("run failed: the targets were not trapped in {} steps", summary.steps);
      return kIncomplete;
    }
    return kOk;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return kError;
  }
}
