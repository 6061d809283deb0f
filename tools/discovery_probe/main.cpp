// swarm_discovery_probe: one of N bare participants, made as every process of a mission
// makes its own (dds::Participant: the same profile, fixed id, lease and initial peers),
// with no endpoints at all. It prints when it knew all N - 1 others, so that
// scripts/discovery_probe measures what participant discovery alone costs on a host
// (docs/hosts.md, "Scale on one host"). It stays until --stay-s so that nobody leaves
// before the slowest one knew everyone.
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "common/exit_codes.hpp"
#include "idl/dds/dds_node.hpp"
#include "idl/dds/dds_setup.hpp"

int main(int argc, char** argv) {
  CLI::App app{"One of N bare participants: prints the seconds until it knew the N - 1 others"};
  int id = 0;
  int participants = 0;
  int domain = 0;
  double stay_s = 300.0;
  swarm::dds::DdsSetup dds_setup;
  app.add_option("--id", id, "participant id (0 .. N - 1)")->required()->check(CLI::NonNegativeNumber);
  app.add_option("--participants", participants, "N")->required()->check(CLI::PositiveNumber);
  app.add_option("--domain", domain, "DDS domain")->required()->check(CLI::Range(0, 232));
  app.add_option("--stay-s", stay_s, "seconds to stay from the start (it gives up then)")->check(CLI::PositiveNumber);
  dds_setup.add_to(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? swarm::kExitOk : swarm::kExitBadInput;
  }
  if (id >= participants) {
    spdlog::error("--id {} out of range: {} participants", id, participants);
    return swarm::kExitBadInput;
  }
  try {
    dds_setup.apply();
    swarm::dds::ParticipantRoster listener;
    const auto start = std::chrono::steady_clock::now();
    swarm::dds::Participant participant(domain, "probe_" + std::to_string(id), id, participants, &listener);
    bool printed = false;
    for (;;) {
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (!printed && static_cast<int>(listener.known()) >= participants - 1) {
        std::printf("{\"id\": %d, \"all_known_s\": %.3f}\n", id, t);
        std::fflush(stdout);
        printed = true;
      }
      if (t >= stay_s) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    if (!printed) std::printf("{\"id\": %d, \"all_known_s\": null, \"known\": %zu}\n", id, listener.known());
    std::fflush(stdout);
    swarm::dds::exit_without_teardown(swarm::kExitOk);
  } catch (const std::exception& e) {
    spdlog::error("probe {}: {}", id, e.what());
    return swarm::kExitError;
  }
}
