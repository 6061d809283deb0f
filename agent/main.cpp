// swarm_agent: one robot of a swarm-bc mission. The same binary runs beside the simulator
// and on a robot computer: it reads only its sensing and its peers' topics over DDS.
#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>

#include "agent/agent_node.hpp"
#include "common/stop_on_signal.hpp"
#include "idl/proto/mission_options.hpp"
#include "common/exit_codes.hpp"
#include "idl/dds/dds_setup.hpp"


int main(int argc, char** argv) {
  CLI::App app{"swarm_agent: one robot of a swarm-bc mission (BC controller over DDS)"};
  swarm::MissionOptions mission_options;
  mission_options.add_to(app);
  int id = -1;
  swarm::dds::DdsSetup dds_setup;
  double world_timeout_s = 120.0;
  std::string log_level = "warn";
  bool rejoin = false;
  std::string stats_json;
  std::string replica_trace;
  app.add_option("--id", id, "this robot's id, 0 .. robots-1")->required()->check(CLI::Range(0, 999));
  dds_setup.add_to(app);
  app.add_option("--world-timeout", world_timeout_s, "seconds without sensing before giving up")
      ->check(CLI::PositiveNumber);
  app.add_flag("--rejoin", rejoin,
               "this process takes over a robot declared dead (killed or stopped): at its scheduled return "
               "(--restart, --stop), else once the world takes it back on request, it takes the shared state from a "
               "peer and carries on");
  app.add_option("--stats-json", stats_json, "at the end, write the samples this process took per topic here (JSON)");
  app.add_option("--replica-trace", replica_trace,
                 "wall clock: write the replica's covered cells to this file (JSON lines) whenever they grow");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  CLI11_PARSE(app, argc, argv);

  auto logger = spdlog::stderr_color_mt("agent" + std::to_string(id));
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::from_str(log_level));

  try {
    const swarm::MissionConfig mission = mission_options.load();
    if (id >= mission.robots.count) {
      spdlog::error("--id {} out of range: the mission has {} robots (ids 0 .. {})", id, mission.robots.count,
                    mission.robots.count - 1);
      return swarm::kExitBadInput;
    }
    if (!replica_trace.empty() && !mission.clock.wall()) {
      spdlog::error("--replica-trace is for the wall clock (lockstep replicas agree at every exchange step)");
      return swarm::kExitBadInput;
    }
    swarm::dds::quiet_fastdds_log();
    dds_setup.apply();
    swarm::AgentNode node(mission, static_cast<swarm::RobotId>(id),
                          swarm::AgentNodeOptions{world_timeout_s, rejoin, replica_trace});
    const swarm::StopOnSignal<swarm::AgentNode> stop_on_signal(node);
    const swarm::AgentNodeStats stats = node.run();
    spdlog::info("agent {}: ended at step {}, {} rejected samples, {} peer wait timeouts", id, stats.last_step,
                 stats.rejected_samples, stats.peer_wait_timeouts);
    if (!stats_json.empty()) swarm::dds::write_process_stats(stats_json, "agent " + std::to_string(id), stats.samples_taken);
    // Its robot is lost: returning lets the node's destructor delete its entities, so
    // the peers see it leave at once rather than when its lease runs out.
    if (stats.robot_lost) return swarm::kExitRobotLost;
    // 0 only when the world ended the run; stopped by a signal before that: 130.
    if (!stats.run_ended) return swarm::kExitInterrupted;
    // Declared dead while the others go on: leave the way DDS expects (the node's
    // destructor deletes every entity, so Fast DDS closes this process's shared-memory
    // listeners and joins its threads). An abrupt exit here, right after SIGCONT while
    // the receive thread works through what queued up during the stop, can leave the
    // port's interprocess mutex locked: every peer that then writes to this port blocks
    // for good (Fast DDS 2.9.1, SharedMemGlobal::Port::try_push), and the run stalls.
    if (stats.declared_dead) return swarm::kExitToRejoin;
    swarm::dds::exit_without_teardown(swarm::kExitOk);
  } catch (const swarm::ScenarioError& e) {
    spdlog::error("{}", e.what());
    return swarm::kExitBadInput;
  } catch (const std::invalid_argument& e) {
    spdlog::error("agent {}: {}", id, e.what());
    return swarm::kExitBadInput;
  } catch (const std::exception& e) {
    spdlog::error("agent {}: {}", id, e.what());
    return swarm::kExitError;
  }
}
