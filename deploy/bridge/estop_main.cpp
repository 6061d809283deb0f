// swarm_estop: stops every robot of a mission (on) or lets them go again (off), through
// the e-stop topic every bridge and the wall-clock world obey within one period
// (docs/robot-bridge.md). It repeats its sample until it has been matched a moment, then
// exits; the sample stays with late joiners only while this process lives (a bridge that
// starts later starts unstopped).
#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <thread>

#include "idl/dds/dds_node.hpp"
#include "swarmPubSubTypes.h"
#include "common/exit_codes.hpp"
#include "idl/dds/dds_setup.hpp"

int main(int argc, char** argv) {
  CLI::App app{"swarm_estop: stop every robot of a mission, or let them go"};
  std::string state;
  int domain = 0;
  std::string reason;
  swarm::dds::DdsSetup dds_setup;
  double hold_s = 1.0;
  int expect_readers = 1;
  app.add_option("state", state, "on (stop every robot) or off (let them go)")->required()->check(CLI::IsMember({"on", "off"}));
  app.add_option("--domain", domain, "DDS domain of the mission")->check(CLI::Range(0, 232));
  app.add_option("--reason", reason, "why (logged by every bridge)");
  dds_setup.add_to(app);
  app.add_option("--expect-readers", expect_readers,
                 "write only once this many readers matched (every bridge, agent and observer of the mission), so "
                 "they all take it at once")
      ->check(CLI::Range(1, 10000));
  app.add_option("--hold", hold_s, "seconds to stay up once matched, so that every reader has it")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  spdlog::set_default_logger(spdlog::stderr_color_mt("estop"));
  try {
    swarm::dds::quiet_fastdds_log();
    dds_setup.apply();
    swarm::dds::Participant participant(domain, swarm::kEStopParticipantName);
    auto* writer = participant.writer(participant.topic<swarm_dds::EStopPubSubType>(swarm::dds::kEStopTopic), "estop_writer");
    swarm_dds::EStop sample;
    sample.seq(1);
    sample.stop(state == "on");
    sample.reason(reason);
    const auto start = std::chrono::steady_clock::now();
    while (swarm::dds::matched_readers(writer) < expect_readers &&
           std::chrono::steady_clock::now() - start < std::chrono::seconds(10)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    const int readers = swarm::dds::matched_readers(writer);
    if (readers < expect_readers) spdlog::warn("only {} of {} readers matched in 10 s", readers, expect_readers);
    // Transient-local: a reader matched later gets it too, while this process lives.
    if (!writer->write(&sample)) {
      spdlog::error("e-stop write failed");
      return swarm::kExitError;
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(hold_s));
    spdlog::info("e-stop {} sent to {} readers", state, swarm::dds::matched_readers(writer));
    if (readers == 0) {
      spdlog::error("no bridge or world on domain {} took the e-stop within 10 s", domain);
      return swarm::kExitError;
    }
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return swarm::kExitError;
  }
}
