// swarm_agent: one robot of a swarm-bc mission. The same binary runs beside the simulator
// and on a robot computer: it reads only its sensing and its peers' topics over DDS.
#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <optional>

#include "agent/agent_node.hpp"
#include "common/stop_on_signal.hpp"
#include "idl/proto/mission_options.hpp"
#include "common/exit_codes.hpp"
#include "idl/dds/dds_setup.hpp"
#include "idl/dds/mission_channel.hpp"


namespace {

/// The domain an awaiting agent listens on: --domain, else $SWARM_DOMAIN, else 0.
int await_domain(const swarm::MissionOptions& options) {
  if (options.domain >= 0) return options.domain;
  if (const char* env = std::getenv("SWARM_DOMAIN"); env != nullptr && *env != '\0') {
    const int d = std::atoi(env);
    if (d < 0 || d > 232 || std::to_string(d) != env) throw std::invalid_argument(std::string("SWARM_DOMAIN '") + env + "' is not a DDS domain (0..232)");
    return d;
  }
  return 0;
}

struct TakenMission {
  std::optional<swarm::MissionConfig> mission;
  int exit_code = swarm::kExitOk;
};

/// Waits for the mission on `domain`, checks it and answers. Its participant is gone on
/// return (the agent's own takes its place).
TakenMission take_mission(int id, int domain, double timeout_s) {
  swarm::StopFlag stop;
  const swarm::StopOnSignal<swarm::StopFlag> stop_on_signal(stop);
  swarm::dds::MissionInbox inbox(domain, id);
  const std::string version = swarm::dds::build_version();
  spdlog::info("agent {}: {} awaits a mission on DDS domain {}", id, version, domain);
  const auto timeout = timeout_s > 0.0 ? std::chrono::milliseconds(static_cast<long long>(timeout_s * 1000.0))
                                       : std::chrono::hours(24 * 365);
  const auto offer = inbox.wait(timeout, stop.requested);
  if (!offer) {
    if (stop.requested) return {std::nullopt, swarm::kExitInterrupted};
    spdlog::error("agent {}: no mission came within {} s", id, timeout_s);
    return {std::nullopt, swarm::kExitError};
  }
  std::string reason;
  swarm::MissionConfig mission;
  if (offer->version != version) {
    reason = "it is for " + offer->version + ", this agent is " + version;
  } else {
    try {
      char name[40];
      std::snprintf(name, sizeof name, "mission %016llx", static_cast<unsigned long long>(offer->mission_id));
      mission = swarm::MissionOptions::from_scenario_bytes(offer->scenario_bytes, name);
      if (id >= mission.robots.count) {
        reason = "it has " + std::to_string(mission.robots.count) + " robots, and this is robot " + std::to_string(id);
      } else if (mission.lockstep.domain_id != domain) {
        reason = "it runs on DDS domain " + std::to_string(mission.lockstep.domain_id) + ", this agent awaits on " +
                 std::to_string(domain);
      }
    } catch (const std::exception& e) {
      reason = e.what();
    }
  }
  inbox.answer(*offer, reason.empty(), reason);
  if (!reason.empty()) {
    spdlog::error("agent {}: refused mission {:016x}: {}", id, offer->mission_id, reason);
    return {std::nullopt, swarm::kExitMissionRefused};
  }
  spdlog::info("agent {}: took mission {:016x} ({}, {} robots, seed {})", id, offer->mission_id, mission.name,
               mission.robots.count, mission.seed);
  return {mission, swarm::kExitOk};
}

}  // namespace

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
  bool await_mission = false;
  app.add_flag("--await-mission", await_mission,
               "take the mission by DDS (published by swarm_world --publish-mission, as swarm_launch does with "
               "--await-agents) instead of a scenario file: check that it is for this build, answer, and run it "
               "(exit 77 if refused); on DDS domain --domain, $SWARM_DOMAIN or 0");
  double await_timeout_s = 0.0;
  app.add_option("--await-timeout", await_timeout_s, "with --await-mission: give up after this many seconds (0: never)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  CLI11_PARSE(app, argc, argv);

  auto logger = spdlog::stderr_color_mt("agent" + std::to_string(id));
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::from_str(log_level));

  try {
    swarm::MissionConfig mission;
    if (await_mission) {
      if (!mission_options.scenario.empty() || !mission_options.set.empty()) {
        spdlog::error("--await-mission takes the whole mission by DDS: no --scenario or --set");
        return swarm::kExitBadInput;
      }
      swarm::dds::quiet_fastdds_log();
      dds_setup.apply();
      const auto taken = take_mission(id, await_domain(mission_options), await_timeout_s);
      if (!taken.mission) return taken.exit_code;
      mission = *taken.mission;
    } else {
      mission = mission_options.load();
    }
    if (id >= mission.robots.count) {
      spdlog::error("--id {} out of range: the mission has {} robots (ids 0 .. {})", id, mission.robots.count,
                    mission.robots.count - 1);
      return swarm::kExitBadInput;
    }
    if (!replica_trace.empty() && !mission.clock.wall()) {
      spdlog::error("--replica-trace is for the wall clock (lockstep replicas agree at every exchange step)");
      return swarm::kExitBadInput;
    }
    if (!await_mission) {
      swarm::dds::quiet_fastdds_log();
      dds_setup.apply();
    }
    swarm::AgentNode node(mission, static_cast<swarm::RobotId>(id),
                          swarm::AgentNodeOptions{world_timeout_s, rejoin, replica_trace});
    const swarm::StopOnSignal<swarm::AgentNode> stop_on_signal(node);
    const swarm::AgentNodeStats stats = node.run();
    spdlog::info("agent {}: ended at step {}, {} rejected samples, {} peer wait timeouts", id, stats.last_step,
                 stats.rejected_samples, stats.peer_wait_timeouts);
    if (!stats_json.empty()) swarm::dds::write_process_stats(stats_json, "agent " + std::to_string(id), stats.samples_taken,
                                                             stats.steps_usage, stats.bytes_taken);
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
