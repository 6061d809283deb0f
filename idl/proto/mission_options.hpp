#pragma once
/// The command-line options every binary accepts to pick and override a scenario, so
/// the launcher can hand the world and each agent exactly the mission it runs.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include <utility>

#include "idl/proto/scenario_loader.hpp"

namespace swarm {

/// A non-negative decimal integer of at most 8 digits (the failure options' fields).
inline bool is_small_count(const std::string& t) {
  return !t.empty() && t.size() < 9 && std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; });
}

/// "ID@STEP" as (ID, STEP), for the options that name a robot and a step.
/// @throws ScenarioError naming `option` if it is not two integers around '@'.
inline std::pair<int, Step> robot_at_step(const std::string& option, const std::string& spec) {
  const auto at = spec.find('@');
  if (at == std::string::npos || !is_small_count(spec.substr(0, at)) || !is_small_count(spec.substr(at + 1))) {
    throw ScenarioError(option + " '" + spec + "': expected ID@STEP, e.g. " + option + " 3@500");
  }
  return {std::stoi(spec.substr(0, at)), static_cast<Step>(std::stoll(spec.substr(at + 1)))};
}

/// "ID@STEP" as a scenario override ("failure { robot: ID step: STEP }").
/// @throws ScenarioError naming the option if it is not two integers around '@'.
inline std::string kill_override(const std::string& spec) {
  const auto [robot, step] = robot_at_step("--kill", spec);
  return "failure { robot: " + std::to_string(robot) + " step: " + std::to_string(step) + " }";
}

/// "ID@STEP:STEPS" as a scenario override (a STOP failure).
/// @throws ScenarioError naming the option if it is not three integers so separated.
inline std::string stop_override(const std::string& spec) {
  const auto at = spec.find('@');
  const auto colon = spec.find(':', at == std::string::npos ? 0 : at);
  if (at == std::string::npos || colon == std::string::npos || !is_small_count(spec.substr(0, at)) ||
      !is_small_count(spec.substr(at + 1, colon - at - 1)) || !is_small_count(spec.substr(colon + 1))) {
    throw ScenarioError("--stop '" + spec + "': expected ID@STEP:STEPS, e.g. --stop 3@500:200");
  }
  return "failure { robot: " + spec.substr(0, at) + " step: " + spec.substr(at + 1, colon - at - 1) +
         " kind: STOP stop_steps: " + spec.substr(colon + 1) + " }";
}

/// "ID@STEP:motors" or "ID@STEP:blind" as a scenario override (a hardware failure).
/// @throws ScenarioError naming the option otherwise.
inline std::string hardware_failure_override(const std::string& spec) {
  const auto colon = spec.rfind(':');
  const std::string kind = colon == std::string::npos ? "" : spec.substr(colon + 1);
  if (kind != "motors" && kind != "blind") {
    throw ScenarioError("--fail '" + spec + "': expected ID@STEP:motors or ID@STEP:blind");
  }
  std::string kill;
  try {
    kill = kill_override(spec.substr(0, colon));
  } catch (const ScenarioError&) {
    throw ScenarioError("--fail '" + spec + "': expected ID@STEP:motors or ID@STEP:blind");
  }
  kill.pop_back();  // the closing brace
  return kill + "kind: " + (kind == "motors" ? "MOTORS" : "BLIND") + " }";
}

/// "ID@STEP" as a scenario override ("restart { robot: ID step: STEP }").
/// @throws ScenarioError naming the option otherwise.
inline std::string restart_override(const std::string& spec) {
  std::string restart;
  try {
    restart = kill_override(spec);
  } catch (const ScenarioError&) {
    throw ScenarioError("--restart '" + spec + "': expected ID@STEP, e.g. --restart 3@900");
  }
  return "restart" + restart.substr(std::string("failure").size());
}

/// A number as text that reads back to the same double.
inline std::string number_text(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

struct MissionOptions {
  std::string scenario;
  int robots = 0;
  long long seed = -1;
  std::string controller;
  int max_steps = 0;
  int domain = -1;
  /// Scenario fields in Protobuf text format, merged over the file in order.
  std::vector<std::string> set;
  /// Scheduled failures "ID@STEP" (SIGKILL of that agent, the world drops the robot).
  std::vector<std::string> kills;
  /// Scheduled stops "ID@STEP:STEPS" (SIGSTOP, SIGCONT STEPS steps later).
  std::vector<std::string> stops;
  /// Hardware failures "ID@STEP:motors|blind" the world simulates.
  std::vector<std::string> hardware_failures;
  /// Restarts "ID@STEP" of agents killed earlier (--kill).
  std::vector<std::string> restarts;
  /// K robots die at seeded random steps (random_failures { count: K }).
  int random_kills = -1;
  /// "lockstep" or "wall" (clock { mode }), and the wall-clock rate (Hz).
  std::string clock;
  double rate_hz = 0.0;

  void add_to(CLI::App& app) {
    app.add_option("--scenario", scenario, "scenario file (.pbtxt); default: the built-in default mission")
        ->check(CLI::ExistingFile);
    app.add_option("--robots", robots, "number of robots (overrides the scenario)")->check(CLI::Range(1, 1000));
    app.add_option("--seed", seed, "scenario seed (overrides the scenario)")->check(CLI::NonNegativeNumber);
    app.add_option("--controller", controller, "controller name (overrides the scenario)");
    app.add_option("--max-steps", max_steps, "step limit (overrides the scenario)")->check(CLI::Range(1, 10000000));
    app.add_option("--domain", domain, "DDS domain id (overrides the scenario)")->check(CLI::Range(0, 232));
    app.add_option("--set", set,
                   "scenario fields in Protobuf text format over the file, repeatable, "
                   "e.g. --set 'controller { bc { a: 0.05 } }'")
        ->take_all();
    app.add_option("--kill", kills, "robot ID dies at the start of step STEP (ID@STEP, repeatable): its agent "
                                    "process gets SIGKILL, the swarm takes over")
        ->take_all();
    app.add_option("--stop", stops, "robot ID's agent process is stopped (SIGSTOP) at step STEP and goes on "
                                    "(SIGCONT) STEPS steps later (ID@STEP:STEPS, repeatable); the world declares the "
                                    "robot dead at STEP, and the agent ends once it reads that")
        ->take_all();
    app.add_option("--fail", hardware_failures,
                   "robot ID's motors stop or its sensor goes blind at step STEP, simulated by the world while "
                   "its agent process lives (ID@STEP:motors or ID@STEP:blind, repeatable)")
        ->take_all();
    app.add_option("--restart", restarts,
                   "robot ID's agent, killed earlier (--kill), is started again at step STEP (ID@STEP, "
                   "repeatable): it takes the shared state from a peer and is back from the step after the next "
                   "exchange")
        ->take_all();
    app.add_option("--random-kills", random_kills,
                   "K robots (none of those of --kill) die at steps drawn from the seed, uniform in the "
                   "scenario's random_failures window (default steps 1..1000)")
        ->check(CLI::Range(0, 100000));
    app.add_option("--clock", clock,
                   "lockstep: the world hands out each step and waits for every command (deterministic); wall: "
                   "every process runs free on its own clock, as on robots (overrides the scenario)")
        ->check(CLI::IsMember({"lockstep", "wall"}));
    app.add_option("--rate", rate_hz, "control rate (Hz) of the wall-clock mode (overrides the scenario)")
        ->check(CLI::Range(0.5, 1000.0));
  }

  /// The arguments that reproduce these options in a child process.
  std::vector<std::string> to_args() const {
    std::vector<std::string> a;
    if (!scenario.empty()) a.insert(a.end(), {"--scenario", scenario});
    if (robots > 0) a.insert(a.end(), {"--robots", std::to_string(robots)});
    if (seed >= 0) a.insert(a.end(), {"--seed", std::to_string(seed)});
    if (!controller.empty()) a.insert(a.end(), {"--controller", controller});
    if (max_steps > 0) a.insert(a.end(), {"--max-steps", std::to_string(max_steps)});
    if (domain >= 0) a.insert(a.end(), {"--domain", std::to_string(domain)});
    for (const auto& snippet : set) a.insert(a.end(), {"--set", snippet});
    for (const auto& k : kills) a.insert(a.end(), {"--kill", k});
    for (const auto& k : stops) a.insert(a.end(), {"--stop", k});
    for (const auto& k : hardware_failures) a.insert(a.end(), {"--fail", k});
    for (const auto& r : restarts) a.insert(a.end(), {"--restart", r});
    if (random_kills >= 0) a.insert(a.end(), {"--random-kills", std::to_string(random_kills)});
    if (!clock.empty()) a.insert(a.end(), {"--clock", clock});
    if (rate_hz > 0.0) a.insert(a.end(), {"--rate", number_text(rate_hz)});
    return a;
  }

  /// to_args() as one line (a checkpoint and a recording name their mission by it).
  std::string args_text() const {
    std::string out;
    for (const auto& a : to_args()) out += (out.empty() ? "" : " ") + a;
    return out;
  }

  /// The options as scenario text, in the order they are merged over the file: --set,
  /// the failures, then the options of single fields (so those win over --set).
  /// @throws ScenarioError naming the option if a failure option is malformed.
  std::vector<ScenarioOverride> overrides() const {
    std::vector<ScenarioOverride> out = set_overrides(set);
    for (const auto& k : kills) out.push_back({kill_override(k), "--kill " + k});
    for (const auto& k : stops) out.push_back({stop_override(k), "--stop " + k});
    for (const auto& k : hardware_failures) out.push_back({hardware_failure_override(k), "--fail " + k});
    for (const auto& r : restarts) out.push_back({restart_override(r), "--restart " + r});
    if (random_kills >= 0) {
      out.push_back({"random_failures { count: " + std::to_string(random_kills) + " }",
                     "--random-kills " + std::to_string(random_kills)});
    }
    if (robots > 0) out.push_back({"robots { count: " + std::to_string(robots) + " }", "--robots " + std::to_string(robots)});
    if (seed >= 0) out.push_back({"seed: " + std::to_string(seed), "--seed " + std::to_string(seed)});
    if (!controller.empty()) {
      if (controller.find_first_of("\"\\\n") != std::string::npos) {
        throw ScenarioError("--controller '" + controller + "': not a controller name");
      }
      out.push_back({"controller { name: \"" + controller + "\" }", "--controller " + controller});
    }
    if (max_steps > 0) {
      out.push_back({"termination { max_steps: " + std::to_string(max_steps) + " }", "--max-steps " + std::to_string(max_steps)});
    }
    if (domain >= 0) out.push_back({"lockstep { domain_id: " + std::to_string(domain) + " }", "--domain " + std::to_string(domain)});
    if (!clock.empty()) {
      out.push_back({std::string("clock { mode: ") + (clock == "wall" ? "WALL" : "LOCKSTEP") + " }", "--clock " + clock});
    }
    if (rate_hz > 0.0) out.push_back({"clock { rate_hz: " + number_text(rate_hz) + " }", "--rate " + number_text(rate_hz)});
    return out;
  }

  /// The scenario with the overrides applied, checked as a whole once all are merged.
  /// @throws ScenarioError if the file is invalid or an override conflicts with it; an
  ///         error in a field an option set names that option.
  /// The mission as the bytes of its merged scenario (swarm_agent --await-mission).
  std::string scenario_bytes() const { return merged_scenario_bytes(scenario, overrides()); }
  /// What load() gives for the bytes of scenario_bytes().
  static MissionConfig from_scenario_bytes(const std::string& bytes, const std::string& source) {
    MissionConfig m = parse_scenario_bytes(bytes, source);
    expand_random_failures(m);
    validate_mission(m);
    return m;
  }
  MissionConfig load() const {
    const std::vector<ScenarioOverride> all = overrides();
    MissionConfig m = scenario.empty() ? default_scenario_with(all) : load_scenario_file(scenario, all);
    expand_random_failures(m);
    validate_mission(m);
    return m;
  }
};

}  // namespace swarm
