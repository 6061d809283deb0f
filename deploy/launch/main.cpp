// swarm_launch: runs a mission and prints its summary.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <fstream>
#include <iostream>

#include "deploy/inproc_driver.hpp"
#include "deploy/progress.hpp"
#include "idl/proto/scenario_loader.hpp"

namespace {

struct Options {
  std::string scenario;
  int robots = 0;
  long long seed = -1;
  std::string controller;
  int max_steps = 0;
  int domain = -1;
  std::string summary_json;
  bool inproc = false;
  bool quiet = false;
};

swarm::MissionConfig mission_from(const Options& o) {
  swarm::MissionConfig m = o.scenario.empty() ? swarm::default_scenario() : swarm::load_scenario_file(o.scenario);
  if (o.robots > 0) {
    if (!m.robots.positions.empty() && static_cast<int>(m.robots.positions.size()) != o.robots) {
      throw swarm::ScenarioError("--robots " + std::to_string(o.robots) + " conflicts with the " +
                                 std::to_string(m.robots.positions.size()) + " start positions listed in " +
                                 o.scenario);
    }
    m.robots.count = o.robots;
  }
  if (o.seed >= 0) m.seed = static_cast<std::uint64_t>(o.seed);
  if (!o.controller.empty()) m.controller.name = o.controller;
  if (o.max_steps > 0) m.termination.max_steps = o.max_steps;
  if (o.domain >= 0) m.lockstep.domain_id = o.domain;
  return m;
}

bool run_ok(const swarm::MissionConfig& m, const swarm::RunSummary& s) {
  return !m.termination.require_full_coverage || s.full_coverage;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"swarm_launch: run a BC swarm mission (world + agents) and print its summary"};
  Options o;
  app.add_option("--scenario", o.scenario, "scenario file (.pbtxt); default: the built-in default mission")
      ->check(CLI::ExistingFile);
  app.add_option("--robots", o.robots, "number of robots (overrides the scenario)")->check(CLI::Range(1, 1000));
  app.add_option("--seed", o.seed, "scenario seed (overrides the scenario)")->check(CLI::NonNegativeNumber);
  app.add_option("--controller", o.controller, "controller name (overrides the scenario)");
  app.add_option("--max-steps", o.max_steps, "step limit (overrides the scenario)")->check(CLI::Range(1, 10000000));
  app.add_option("--domain", o.domain, "DDS domain id (overrides the scenario)")->check(CLI::Range(0, 232));
  app.add_option("--summary-json", o.summary_json, "write the run summary as JSON to this file");
  app.add_flag("--inproc", o.inproc, "run agents and world in this process, without DDS (same result)");
  app.add_flag("-q,--quiet", o.quiet, "no progress bar");
  CLI11_PARSE(app, argc, argv);

  try {
    const swarm::MissionConfig mission = mission_from(o);
    swarm::ProgressBar bar(!o.quiet, mission.robots.count, mission.termination.max_steps);
    swarm::RunSummary summary;
    if (o.inproc) {
      summary = swarm::run_inproc(mission, [&bar](swarm::Step k, double pct, int live) { bar.update(k, pct, live); });
    } else {
      spdlog::error("multi-process mode is not available in this build yet; use --inproc");
      return 2;
    }
    bar.finish();
    std::cout << "Summary (" << (o.inproc ? "in-process" : "multi-process") << ")\n" << swarm::to_table(summary);
    if (!o.summary_json.empty()) {
      std::ofstream out(o.summary_json);
      out << swarm::to_json(summary) << '\n';
      if (!out) {
        spdlog::error("cannot write summary to {}", o.summary_json);
        return 1;
      }
    }
    if (!run_ok(mission, summary)) {
      spdlog::error("run failed: coverage {:.2f}% after {} steps (the scenario requires full coverage)",
                    summary.coverage_pct, summary.steps);
      return 3;
    }
    return 0;
  } catch (const swarm::ScenarioError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
