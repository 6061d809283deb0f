#pragma once
/// Reads scenario files (Protobuf text format) into the cores' MissionConfig.
#include <stdexcept>
#include <string>
#include <vector>

#include "common/mission.hpp"

namespace swarm {

/// A scenario that cannot be used; what() names the file, line and field.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Scenario text merged over a file, with the command-line option it came from, so an
/// error in a field it sets names the option instead of a line of the file.
struct ScenarioOverride {
  /// Protobuf text format, e.g. "robots { count: 12 }".
  std::string text;
  /// The option as the user typed it, e.g. "--robots 12" or "--set 'controller { ... }'".
  std::string option;
};

/// Each snippet as a `--set` option.
std::vector<ScenarioOverride> set_overrides(const std::vector<std::string>& snippets);

/// @param source name used in error messages (usually the file path).
/// @param overrides snippets in the same text format merged over the file in order
///        (`swarm_launch --set`), e.g. "controller { bc { a: 0.05 } }".
/// @throws ScenarioError on a syntax error, unknown field or out-of-range value.
/// Every field is checked once all overrides are merged.
MissionConfig parse_scenario_with(const std::string& text, const std::string& source,
                                  const std::vector<ScenarioOverride>& overrides);
/// The same, each override a `--set` option.
MissionConfig parse_scenario(const std::string& text, const std::string& source,
                             const std::vector<std::string>& overrides = {});
/// The scenario file at `path` ("" for the built-in default) with `overrides` merged, as
/// the bytes of a swarm.scenario.Scenario: the mission swarm_launch publishes to agents
/// that await one (swarm_agent --await-mission). @throws ScenarioError as load_scenario_file.
std::string merged_scenario_bytes(const std::string& path, const std::vector<ScenarioOverride>& overrides);
/// Reads such bytes. @throws ScenarioError (named `source`) if they are not a scenario
/// or the scenario is invalid.
MissionConfig parse_scenario_bytes(const std::string& bytes, const std::string& source);
/// @throws ScenarioError if the file cannot be read or is invalid.
MissionConfig load_scenario_file(const std::string& path, const std::vector<ScenarioOverride>& overrides = {});
/// Draws the random failures (random_failures, from the mission's seed stream
/// kFailureStream) into `failures` and clears the count, so a second call changes
/// nothing. Call once the seed and the robot count are final.
/// @throws ScenarioError if more robots should fail than have no failure scheduled.
void expand_random_failures(MissionConfig& mission);
/// Checks a mission after command-line overrides (controller name known).
/// @throws ScenarioError naming the offending option.
void validate_mission(const MissionConfig& mission);
/// The built-in default mission (used by scripts/run when no file is given).
MissionConfig default_scenario(const std::vector<std::string>& overrides = {});
MissionConfig default_scenario_with(const std::vector<ScenarioOverride>& overrides);

}  // namespace swarm
