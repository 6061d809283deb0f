// Scenario files: errors name the file, line and field.
#include <gtest/gtest.h>

#include <set>

#include "idl/proto/mission_options.hpp"
#include "idl/proto/scenario_loader.hpp"

namespace swarm {
namespace {

std::string error_of(const std::string& text) {
  try {
    parse_scenario(text, "bad.pbtxt");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(Scenario, DefaultIsValid) {
  const MissionConfig m = default_scenario();
  EXPECT_GT(m.robots.count, 1);
  EXPECT_NEAR(m.grid_length(), m.sensing_range * std::sqrt(2.0), 1e-12);
}

TEST(Scenario, ParsesFields) {
  const auto m = parse_scenario("name: 'x' seed: 5 field { width: 20 height: 10 } robots { count: 3 }", "x");
  EXPECT_EQ(m.name, "x");
  EXPECT_EQ(m.seed, 5u);
  EXPECT_EQ(m.field.width, 20.0);
  EXPECT_EQ(m.robots.count, 3);
}

TEST(Scenario, OutOfRangeValueNamesFileLineAndField) {
  const auto e = error_of("name: 'x'\nrobots {\n  count: 0\n}\n");
  EXPECT_NE(e.find("bad.pbtxt:3"), std::string::npos) << e;
  EXPECT_NE(e.find("robots.count"), std::string::npos) << e;
  // A helper that would join for less work than its trip.
  const auto help = error_of("controller {\n  bc { help_min_work_per_travel: 0.5 }\n}\n");
  EXPECT_NE(help.find("bad.pbtxt:2"), std::string::npos) << help;
  EXPECT_NE(help.find("controller.bc.help_min_work_per_travel"), std::string::npos) << help;
}

TEST(Scenario, ProximityRangeIsAutoOrAtLeastTheSensingRange) {
  // Auto: 2 V + 3 body = 2 x 0.8 sqrt(2) + 0.15 with the defaults.
  EXPECT_NEAR(default_scenario().proximity_range(), 2.0 * 0.8 * std::sqrt(2.0) + 0.15, 1e-12);
  EXPECT_EQ(parse_scenario("robots { proximity_range: 3 }", "x").proximity_range(), 3.0);
  // Slow robots: never below R.
  EXPECT_EQ(parse_scenario("robots { max_speed: 0.1 }", "x").proximity_range(), 0.8);
  const auto e = error_of("sensing_range: 1\nrobots {\n  proximity_range: 0.5\n}\n");
  EXPECT_NE(e.find("bad.pbtxt:3"), std::string::npos) << e;
  EXPECT_NE(e.find("robots.proximity_range"), std::string::npos) << e;
  EXPECT_NE(e.find("below sensing_range"), std::string::npos) << e;
}

TEST(Scenario, UnknownFieldIsAnError) {
  const auto e = error_of("name: 'x'\nrobotz { count: 3 }\n");
  EXPECT_NE(e.find("bad.pbtxt:2"), std::string::npos) << e;
  EXPECT_NE(e.find("robotz"), std::string::npos) << e;
}

TEST(Scenario, UnknownControllerIsAnError) {
  const auto e = error_of("controller { name: 'nope' }\n");
  EXPECT_NE(e.find("controller.name"), std::string::npos) << e;
  EXPECT_NE(e.find("nope"), std::string::npos) << e;
}

TEST(Scenario, OverridesAreMergedOverTheFileInOrder) {
  const auto m = parse_scenario("seed: 5 robots { count: 3 body_radius: 0.2 } controller { bc { a: 0.1 } }", "x",
                                {"robots { count: 7 }", "controller { bc { help_min_work_per_travel: 3 } }",
                                 "robots { count: 9 }"});
  EXPECT_EQ(m.seed, 5u);
  EXPECT_EQ(m.robots.count, 9);            // the last one wins
  EXPECT_EQ(m.robots.body_radius, 0.2);    // siblings of an overridden field stay
  EXPECT_EQ(m.controller.bc.a, 0.1);
  EXPECT_EQ(m.controller.bc.help_min_work_per_travel, 3.0);
}

TEST(Scenario, BadOverrideNamesTheOverride) {
  try {
    parse_scenario("seed: 5", "x", {"robots { cont: 7 }"});
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("--set 'robots { cont: 7 }'"), std::string::npos) << e.what();
  }
  try {
    parse_scenario("seed: 5", "x", {"robots { count: -1 }"});
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("robots.count"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--set"), std::string::npos) << e.what();
  }
}

TEST(Scenario, SyntaxErrorIsAnError) {
  EXPECT_NE(error_of("field { width: }").find("bad.pbtxt:1"), std::string::npos);
}

}  // namespace
}  // namespace swarm

namespace swarm {
namespace {

TEST(Scenario, AutoExchangePeriodGrowsWithTheSwarm) {
  auto m = parse_scenario("robots { count: 30 } lockstep { exchange_period: 0 }", "x");
  EXPECT_EQ(m.exchange_period(), 15);
  m.robots.count = 31;
  EXPECT_EQ(m.exchange_period(), 16);  // ceil(31 / 2)
  m.robots.count = 48;
  EXPECT_EQ(m.exchange_period(), 24);
  m.robots.count = 20;
  EXPECT_EQ(m.exchange_period(), 10);
  m.robots.count = 4;
  EXPECT_EQ(m.exchange_period(), 10);
  EXPECT_EQ(parse_scenario("lockstep { exchange_period: 7 }", "x").exchange_period(), 7);
  EXPECT_NE(error_of("lockstep { exchange_period: -1 }").find("lockstep.exchange_period"), std::string::npos);
}

}  // namespace
}  // namespace swarm

#include "idl/proto/mission_options.hpp"

namespace swarm {
namespace {

TEST(Scenario, KillOptionsBecomeScheduledFailures) {
  EXPECT_EQ(kill_override("3@500"), "failure { robot: 3 step: 500 }");
  EXPECT_THROW(kill_override("3"), ScenarioError);
  EXPECT_THROW(kill_override("a@5"), ScenarioError);
  EXPECT_THROW(kill_override("3@"), ScenarioError);
  const auto m = parse_scenario("robots { count: 4 }", "x", {kill_override("2@10")});
  ASSERT_EQ(m.failures.size(), 1u);
  EXPECT_EQ(m.failures[0].robot, 2);
  EXPECT_EQ(m.failures[0].step, 10);
  try {
    parse_scenario("robots { count: 4 }", "x", {kill_override("7@10")});
    FAIL() << "robot 7 of 4 accepted";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("failure[0].robot"), std::string::npos) << e.what();
  }
}

TEST(Scenario, RestartOptionsComeBackAfterAKillAtTheStepAfterAnExchange) {
  EXPECT_EQ(restart_override("3@900"), "restart { robot: 3 step: 900 }");
  for (const char* bad : {"3", "3@", "x@9", "3@9:2"}) EXPECT_THROW(restart_override(bad), ScenarioError) << bad;
  const auto m = parse_scenario("robots { count: 4 } lockstep { exchange_period: 10 }", "x",
                                {kill_override("2@10"), restart_override("2@45")});
  ASSERT_EQ(m.restarts.size(), 1u);
  EXPECT_EQ(m.restarts[0].robot, 2);
  EXPECT_EQ(m.rejoin_step(m.restarts[0]), 51);  // the exchange of step 50, then back
  EXPECT_EQ(m.rejoin_step(RestartSpec{2, 41}), 41);
  EXPECT_EQ(m.rejoin_step(RestartSpec{2, 42}), 51);
  auto error_of = [](const std::vector<std::string>& overrides) {
    try {
      parse_scenario("robots { count: 4 }", "x", overrides);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(error_of({restart_override("2@45")}).find("restart[0].robot': robot 2 has no KILL failure"), std::string::npos)
      << error_of({restart_override("2@45")});
  EXPECT_NE(error_of({kill_override("2@50"), restart_override("2@45")}).find("restart[0].step"), std::string::npos);
  EXPECT_NE(error_of({stop_override("2@10:5"), restart_override("2@45")}).find("no KILL failure"), std::string::npos);
  EXPECT_NE(error_of({kill_override("2@10"), restart_override("2@45"), restart_override("2@95")}).find("restarts twice"),
            std::string::npos);
}

TEST(Scenario, StopOptionsBecomeStopFailures) {
  EXPECT_EQ(stop_override("3@500:20"), "failure { robot: 3 step: 500 kind: STOP stop_steps: 20 }");
  for (const char* bad : {"3@500", "3:20", "3@:20", "a@5:2", "3@5:"}) EXPECT_THROW(stop_override(bad), ScenarioError) << bad;
  const auto m = parse_scenario("robots { count: 4 }", "x", {stop_override("1@10:30"), kill_override("2@12")});
  ASSERT_EQ(m.failures.size(), 2u);
  EXPECT_EQ(m.failures[0].kind, FailureSpec::Kind::kStop);
  EXPECT_EQ(m.failures[0].stop_steps, 30);
  EXPECT_EQ(m.failures[1].kind, FailureSpec::Kind::kKill);
  EXPECT_THROW(parse_scenario("robots { count: 4 } failure { robot: 1 step: 5 kind: STOP }", "x"), ScenarioError);
}

TEST(Scenario, RandomFailuresAreAPureFunctionOfTheSeedAndSpareListedRobots) {
  auto draw = [](std::uint64_t seed) {
    MissionConfig m = parse_scenario("robots { count: 10 } random_failures { count: 4 first_step: 5 last_step: 50 }",
                                     "x", {kill_override("3@7")});
    m.seed = seed;
    expand_random_failures(m);
    expand_random_failures(m);  // a second call draws nothing more
    return m.failures;
  };
  const auto a = draw(1);
  ASSERT_EQ(a.size(), 5u);
  std::set<int> robots;
  for (const auto& f : a) {
    robots.insert(f.robot);
    EXPECT_GE(f.step, 5);
    EXPECT_LE(f.step, 50);
  }
  EXPECT_EQ(robots.size(), 5u);  // robot 3 (listed) is not drawn again
  const auto b = draw(1);
  const auto c = draw(2);
  auto same = [](const std::vector<FailureSpec>& x, const std::vector<FailureSpec>& y) {
    if (x.size() != y.size()) return false;
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (x[i].robot != y[i].robot || x[i].step != y[i].step) return false;
    }
    return true;
  };
  EXPECT_TRUE(same(a, b));
  EXPECT_FALSE(same(a, c));
  MissionConfig too_many = parse_scenario("robots { count: 3 } random_failures { count: 3 }", "x", {kill_override("0@5")});
  EXPECT_THROW(expand_random_failures(too_many), ScenarioError);
}

}  // namespace
}  // namespace swarm

#include "tests/unit/test_files.hpp"

namespace swarm {
namespace {

/// The error of loading `options`, or "accepted".
std::string load_error(const MissionOptions& options) {
  try {
    options.load();
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "accepted";
}

/// A scenario file in the temporary folder, removed with this object.
struct ScenarioFile {
  ScenarioFile(const std::string& name, const std::string& text) : path(test::temp_path(name)) {
    test::write_bytes(path, text);
  }
  ~ScenarioFile() { std::filesystem::remove(path); }
  ScenarioFile(const ScenarioFile&) = delete;
  ScenarioFile& operator=(const ScenarioFile&) = delete;
  /// Options that load this file.
  MissionOptions options() const {
    MissionOptions o;
    o.scenario = path;
    return o;
  }
  const std::string path;
};

TEST(MissionOptions, OptionsAreCheckedOnlyOnceAllAreApplied) {
  const ScenarioFile scenario("ten_robots.pbtxt", "name: 'ten'\nrobots {\n  count: 10\n}\nfailure { robot: 9 step: 100 }\n");
  const std::string& file = scenario.path;
  MissionOptions o = scenario.options();
  o.robots = 12;
  o.kills = {"11@1500"};  // robot 11 exists once --robots 12 is applied
  EXPECT_EQ(load_error(o), "accepted");
  EXPECT_EQ(o.load().robots.count, 12);
  // A robot outside the mission: the error names the option that asked for it, not a line.
  o.kills = {"3@5", "12@1500"};
  const std::string e = load_error(o);
  EXPECT_EQ(e.rfind("--kill 12@1500: field 'failure[0].robot': must be in [0, 11]", 0), 0u) << e;
  EXPECT_EQ(e.find(":?:"), std::string::npos) << e;
  // A field of the file that no longer fits names its line, and the options applied.
  o.kills.clear();
  o.robots = 5;
  const std::string f = load_error(o);
  EXPECT_NE(f.find(file + ":5: field 'failure[0].robot': must be in [0, 4]"), std::string::npos) << f;
  EXPECT_NE(f.find("(after --robots 5)"), std::string::npos) << f;
  // Options of single fields name themselves too.
  o.robots = 0;
  o.max_steps = 0;
  o.set = {"termination { max_steps: 0 }"};
  EXPECT_NE(load_error(o).find("--set 'termination { max_steps: 0 }': field 'termination.max_steps'"), std::string::npos)
      << load_error(o);
  o.set.clear();
  o.controller = "nope";
  EXPECT_NE(load_error(o).find("--controller nope: field 'controller.name': unknown controller 'nope'"), std::string::npos)
      << load_error(o);
}

TEST(MissionOptions, RobotsConflictingWithListedStartsNameTheOption) {
  const ScenarioFile scenario("two_starts.pbtxt", "robots {\n  position { x: 1 y: 1 }\n  position { x: 2 y: 2 }\n}\n");
  MissionOptions o = scenario.options();
  o.robots = 3;
  EXPECT_NE(load_error(o).find("--robots 3: field 'robots.count': is 3 but 2 positions are listed"), std::string::npos)
      << load_error(o);
}

}  // namespace
}  // namespace swarm

namespace swarm {
namespace {

TEST(Scenario, WallClockModeAndItsRadioAreCheckedWhereTheyAreSet) {
  const auto m = parse_scenario("clock { mode: WALL rate_hz: 50 }\nlink { loss_pct: 5 latency_ms: 50 }\n"
                                "noise { range_sigma: 0.02 }", "x");
  EXPECT_TRUE(m.clock.wall());
  EXPECT_EQ(m.clock.rate_hz, 50.0);
  EXPECT_EQ(m.link.loss_pct, 5.0);
  EXPECT_EQ(m.noise.range_sigma, 0.02);
  // Commands may hold 3 periods and the latency twice (sensing and command: 2 x 50 ms, 5
  // periods at 50 Hz): robots that far apart see each other.
  EXPECT_EQ(m.clock.hold_periods(m.link), 8);
  EXPECT_NEAR(m.proximity_range(), 2.0 * 8 * m.max_speed() + m.robot_clearance(), 1e-12);
  EXPECT_FALSE(default_scenario().clock.wall());
  // Lockstep stays a pure function of scenario and seed: no simulated radio there.
  const auto noisy = error_of("name: 'x'\nnoise { range_sigma: 0.1 }\n");
  EXPECT_NE(noisy.find("bad.pbtxt:2"), std::string::npos) << noisy;
  EXPECT_NE(noisy.find("WALL } or localization { mode: RELATIVE } only"), std::string::npos) << noisy;
  const auto rate = error_of("clock {\n  mode: WALL\n  rate_hz: 0\n}\n");
  EXPECT_NE(rate.find("bad.pbtxt:3"), std::string::npos) << rate;
  EXPECT_NE(rate.find("clock.rate_hz"), std::string::npos) << rate;
  EXPECT_NE(error_of("clock { mode: WALL }\nlink { loss_pct: 101 }").find("link.loss_pct"), std::string::npos);
  const auto stop = error_of("clock { mode: WALL }\nrobots { count: 4 }\nfailure { robot: 1 step: 5 kind: STOP stop_steps: 9 }");
  EXPECT_NE(stop.find("bad.pbtxt:3"), std::string::npos) << stop;
  EXPECT_NE(stop.find("SIGSTOP"), std::string::npos) << stop;
}

TEST(Scenario, CoverageRelayIsTheLockstepDefault) {
  // Unset: the world relays in lockstep, and nobody on the wall clock.
  EXPECT_TRUE(default_scenario().lockstep.coverage_relay);
  EXPECT_FALSE(parse_scenario("clock { mode: WALL }", "x").lockstep.coverage_relay);
  EXPECT_TRUE(parse_scenario("lockstep { coverage_relay: true }", "x").lockstep.coverage_relay);
  EXPECT_FALSE(parse_scenario("lockstep { coverage_relay: false }", "x").lockstep.coverage_relay);
  EXPECT_FALSE(parse_scenario("clock { mode: WALL }\nlockstep { coverage_relay: false }", "x").lockstep.coverage_relay);
  // On the wall clock there is no world to relay the deltas.
  const auto wall = error_of("clock { mode: WALL }\nlockstep { coverage_relay: true }");
  EXPECT_NE(wall.find("lockstep.coverage_relay"), std::string::npos) << wall;
  EXPECT_NE(wall.find("wall clock"), std::string::npos) << wall;
}

TEST(Scenario, ClockOptionsOverrideTheScenarioAndNameThemselves) {
  MissionOptions options;
  options.clock = "wall";
  options.rate_hz = 12.5;
  const MissionConfig m = options.load();
  EXPECT_TRUE(m.clock.wall());
  EXPECT_EQ(m.clock.rate_hz, 12.5);
  const auto args = options.to_args();
  EXPECT_NE(std::find(args.begin(), args.end(), "--clock"), args.end());
  options.set = {"noise { odometry_sigma: 0.01 }"};
  options.clock = "lockstep";
  options.rate_hz = 0.0;
  try {
    options.load();
    ADD_FAILURE() << "noise in lockstep accepted";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("--set"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace swarm
