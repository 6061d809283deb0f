// swarm_world: the simulator process. Runs one mission in lockstep with the agents over
// DDS and writes the ground-truth summary.
#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <thread>
#include <iostream>

#include "common/progress_ticker.hpp"
#include "common/stop_on_signal.hpp"
#include "idl/proto/mission_options.hpp"
#include "deploy/view/view_server.hpp"
#include "world/world_node.hpp"
#include "common/exit_codes.hpp"
#include "idl/dds/dds_setup.hpp"
#include "idl/dds/mission_channel.hpp"
#include "world/mission_announcer.hpp"


int main(int argc, char** argv) {
  CLI::App app{"swarm_world: the simulator of a swarm-bc mission (ground truth, lockstep driver)"};
  swarm::MissionOptions mission_options;
  mission_options.add_to(app);
  swarm::dds::DdsSetup dds_setup;
  std::string summary_json;
  double discovery_timeout_s = 60.0;
  int step_period_ms = 0;
  std::string log_level = "warn";
  std::string checkpoint;
  std::string resume;
  swarm::Step checkpoint_every = 32;
  std::string record;
  swarm::Step record_every = 1;
  int http_port = -1;
  std::string http_host = "127.0.0.1";
  dds_setup.add_to(app);
  app.add_option("--summary-json", summary_json, "write the run summary as JSON to this file");
  std::string stats_json;
  app.add_option("--stats-json", stats_json, "at the end, write the samples this process took per topic here (JSON)");
  swarm::ProgressLineOptions progress;
  progress.add_to(app);
  app.add_option("--discovery-timeout", discovery_timeout_s, "seconds to wait for all agents")->check(CLI::PositiveNumber);
  app.add_option("--step-period-ms", step_period_ms,
                 "start a step at most every this many ms (wall-clock pacing, to watch or to test a run in real "
                 "time; the results do not change); 0: as fast as the agents go")
      ->check(CLI::Range(0, 60000));
  app.add_option("--checkpoint", checkpoint,
                 "write the checkpoint (the journal of applied commands) to this file as the run goes");
  app.add_option("--checkpoint-every", checkpoint_every, "steps between two writes of the checkpoint")
      ->check(CLI::Range(swarm::Step{1}, swarm::kMaxCheckpointEvery));
  app.add_option("--resume", resume,
                 "restart a killed world: replay this checkpoint (same mission arguments), then go on and "
                 "keep writing it")
      ->check(CLI::ExistingFile)
      ->excludes("--checkpoint");
  app.add_option("--record", record,
                 "record the run to this file as it goes (length-delimited Protobuf: poses, modes, visits, events, "
                 "the summary; read by swarm_render)");
  app.add_option("--record-every", record_every, "a step frame of the recording every this many steps (visits and "
                                                 "events in between are kept)")
      ->check(CLI::Range(swarm::Step{1}, swarm::Step{100000}));
  app.add_option("--http", http_port,
                 "serve the live view of this run at http://127.0.0.1:PORT/ (0: any free port, printed); it reads "
                 "the recording (--record, or a temporary one); agents are killed from the page only under "
                 "swarm_launch --view")
      ->check(CLI::Range(0, 65535));
  app.add_option("--http-host", http_host, "address the live view listens on (default loopback only)");
  bool publish_mission = false;
  app.add_flag("--publish-mission", publish_mission,
               "publish the mission by DDS to agents that await one (swarm_agent --await-mission, e.g. started at "
               "boot on robot computers); a robot that refuses it stops the run");
  std::string mission_version = swarm::dds::build_version();
  app.add_option("--mission-version", mission_version,
                 "the build the published mission says it is for (default: this one; tests pretend another)");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  CLI11_PARSE(app, argc, argv);

  auto logger = spdlog::stderr_color_mt("world");
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::from_str(log_level));

  try {
    const swarm::MissionConfig mission = mission_options.load();
    swarm::dds::quiet_fastdds_log();
    dds_setup.apply();
    swarm::WorldNodeOptions options;
    options.discovery_timeout_s = discovery_timeout_s;
    options.step_period = std::chrono::milliseconds(step_period_ms);
    options.checkpoint_path = checkpoint;
    options.checkpoint_every = checkpoint_every;
    options.resume_path = resume;
    options.record_path = record;
    options.record_every = record_every;
    std::optional<swarm::TemporaryRecording> temporary;  // outlives the view that reads it
    std::unique_ptr<swarm::ViewServer> view;
    if (http_port >= 0) {
      if (options.record_path.empty()) {
        temporary.emplace("swarm_world_view_");
        options.record_path = temporary->path();
      }
      std::filesystem::remove(options.record_path);
      view = std::make_unique<swarm::ViewServer>(
          swarm::ViewOptions{http_host, http_port, options.record_path, false, {}});
      std::cerr << "live view: " << view->url() << std::endl;
    }
    options.mission_args = mission_options.args_text();
    if (progress.lines) {
      options.progress = [gate = progress.gate()](
                             swarm::Step k, double pct, int live) mutable {
        if (!gate.due(k)) return;
        std::printf("progress %u %.4f %d\n", k, pct, live);
        std::fflush(stdout);
      };
    }
    swarm::WorldNode node(mission, options);
    const swarm::StopOnSignal<swarm::WorldNode> stop_on_signal(node);
    std::unique_ptr<swarm::MissionAnnouncer> announcer;
    if (publish_mission) {
      announcer = std::make_unique<swarm::MissionAnnouncer>(mission.lockstep.domain_id, mission_options.scenario_bytes(),
                                                            mission_version, mission.robots.count,
                                                            [&node](const std::string&) { node.stop(); });
    }
    std::signal(SIGPIPE, SIG_IGN);  // a closed progress pipe must not kill the run's end
    swarm::RunSummary summary = node.run();
    summary.discovery = swarm::dds::describe(swarm::dds::network());
    // The launcher reads the summary here, wherever this process runs.
    if (progress.lines) std::printf("%s%s\n", swarm::kSummaryLinePrefix, swarm::to_json(summary, -1).c_str());
    std::fflush(stdout);
    if (!summary_json.empty()) {
      std::ofstream out(summary_json);
      out << swarm::to_json(summary) << '\n';
      if (!out) {
        spdlog::error("cannot write the summary to {}", summary_json);
        return swarm::kExitError;
      }
    }
    if (!progress.lines) std::cout << swarm::to_table(summary);
    if (!stats_json.empty()) {
      auto extra = node.steps_usage();
      extra["discovery_s"] = node.discovery_seconds();
      swarm::dds::write_process_stats(stats_json, "world", node.samples_taken(), extra, node.bytes_taken());
    }
    if (announcer && !announcer->refusal().empty()) {
      spdlog::error("the run was stopped: {}", announcer->refusal());
      return swarm::kExitRunFailed;
    }
    if (node.stopped()) {
      spdlog::error("the run was stopped at step {} before its end", summary.steps);
      return swarm::kExitInterrupted;
    }
    int code = swarm::kExitOk;
    if (mission.termination.require_full_coverage && !summary.full_coverage) code = swarm::kExitIncomplete;
    if (mission.trapping.enabled && mission.trapping.hold_steps > 0 && !summary.time_to_trap) code = swarm::kExitIncomplete;
    if (view) std::this_thread::sleep_for(std::chrono::seconds(1));  // the page gets the last frames and the summary
    temporary.reset();  // exit_without_teardown skips destructors
    swarm::dds::exit_without_teardown(code);
  } catch (const swarm::RecordingError& e) {
    spdlog::error("{}", e.what());
    return swarm::kExitError;
  } catch (const swarm::CheckpointError& e) {
    spdlog::error("{}", e.what());
    return swarm::kExitBadInput;
  } catch (const swarm::ScenarioError& e) {
    spdlog::error("{}", e.what());
    return swarm::kExitBadInput;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return swarm::kExitError;
  }
}
