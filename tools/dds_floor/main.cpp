/// swarm_dds_floor: the lockstep's traffic over Fast DDS with no swarm logic, to measure
/// what the middleware alone costs on this machine (scripts/bench speed, docs/results.md
/// "Lockstep speed").
///
/// One process per role, as in a mission: `--role world` and `--role agent --id i` for
/// i = 0..N-1, with the mission's participant names and ids, topics, types, endpoints and
/// XML profiles (deploy/qos). Per step k, as the world and agent nodes do:
///   1. the world writes robot i's sensing on swarm/sensing/<i>;
///   2. every agent takes it; at step 0 it writes its robot_state, waits for every
///      peer's and deletes its robot_state reader; at every exchange step (k a multiple of --exchange-period) it writes a
///      coverage delta and waits until it has every peer's delta of step k;
///   3. every agent writes its command; the world waits for all N commands of step k.
/// With --relay the agents send their deltas to the world alone, which sends each agent
/// all of step k's in one sample once it has them, as a mission with lockstep {
/// coverage_relay: true } does.
/// Samples are padded to the mean CDR sizes a mission measured (--sensing-bytes,
/// --coverage-bytes: bytes_taken / samples_taken of its --stats-json). The agents assert
/// their robot_state liveliness as the agents do. The world prints one JSON line:
/// {"steps", "wall_s", "steps_per_s", "discovery_s"}; --stats-json writes each process's
/// samples taken and getrusage (dds::write_process_stats), as swarm_world and
/// swarm_agent do.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <atomic>
#include <map>
#include <chrono>
#include <cstdint>
#include <iostream>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "common/discovery_timing.hpp"
#include "common/exit_codes.hpp"
#include "common/participant_ids.hpp"
#include "idl/dds/convert.hpp"
#include "idl/dds/dds_node.hpp"
#include "swarmPubSubTypes.h"

namespace {

using Clock = std::chrono::steady_clock;
namespace fdds = eprosima::fastdds::dds;

/// Robots the QoS profiles' resource limits hold (deploy/qos: 1024 keyed instances).
constexpr int kMaxRobots = 1024;

/// What both roles are told.
struct FloorOptions {
  std::string role;
  int id = -1;
  int robots = 10;
  int steps = 2000;
  int exchange_period = 10;
  int domain = 11;
  /// Mean CDR sizes (bytes) the samples are padded to; at least the size of an empty one.
  std::size_t sensing_bytes = 0;
  std::size_t coverage_bytes = 0;
  /// How long to wait for discovery, and then for any one sample (s).
  double discovery_timeout_s = 120.0;
  double sample_timeout_s = 10.0;
  std::string stats_json;
  std::string qos;
  /// The coverage deltas go to the world, which sends each agent all of them in one
  /// sample (swarm/coverage_relay) instead of every agent to every agent.
  bool relay = false;
};

/// Robot i's sensing of step k: the live ids as a mission's (all N), and neighbour
/// readings until the sample reaches `bytes`.
swarm_dds::Sensing floor_sensing(int robot, int robots, std::uint32_t step, std::size_t bytes,
                                 swarm::dds::Phase phase = swarm::dds::Phase::kRunning) {
  swarm_dds::Sensing s;
  s.robot_id(static_cast<std::uint16_t>(robot));
  s.step(step);
  s.phase(static_cast<std::uint8_t>(phase));
  for (int i = 0; i < robots; ++i) s.live_robots().push_back(static_cast<std::uint16_t>(i));
  while (swarm_dds::Sensing::getCdrSerializedSize(s) < bytes) {
    swarm_dds::RangeBearing r;
    r.id(0);
    r.range(1.0);
    r.bearing(0.5);
    s.neighbours().push_back(r);
  }
  return s;
}

/// Robot i's coverage delta of step k: cell counters until the sample reaches `bytes`.
swarm_dds::Coverage floor_delta(int robot, std::uint32_t step, std::size_t bytes) {
  swarm_dds::Coverage d;
  d.robot_id(static_cast<std::uint16_t>(robot));
  d.step(step);
  std::uint32_t cell = 0;
  while (swarm_dds::Coverage::getCdrSerializedSize(d) < bytes) {
    swarm_dds::CellCount c;
    c.cell(cell++);
    c.count(1);
    d.counts().push_back(c);
  }
  return d;
}

/// Waits on `waker` until `done()` holds, draining through `drain()` first each time.
/// @throws std::runtime_error naming `what` after `timeout_s` without it.
template <class Drain, class Missing>
void wait_until(swarm::dds::Waker& waker, double timeout_s, const std::string& what, Drain drain, Missing missing) {
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  while (true) {
    const auto seen = waker.generation();
    drain();
    const std::size_t left = missing();
    if (left == 0) return;
    if (!waker.wait_after(seen, deadline, left) && Clock::now() >= deadline) {
      throw std::runtime_error("timed out waiting for " + what);
    }
  }
}

/// Polls `done()` every 20 ms. @throws std::runtime_error naming `what` after `timeout_s`.
template <class Done>
void poll_until(double timeout_s, const std::string& what, Done done) {
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  while (!done()) {
    if (Clock::now() >= deadline) throw std::runtime_error("discovery timed out: " + what);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// What the steps alone cost (from the first step's sensing to the last command), for
/// --stats-json: discovery's traffic at the start is not the floor of a step.
std::map<std::string, double> steps_cost(const swarm::dds::ProcessUsage& at_start, std::uint64_t taken_at_start,
                                         std::uint64_t taken_now) {
  auto cost = swarm::dds::steps_usage(at_start, swarm::dds::ProcessUsage::now());
  cost["steps_samples_taken"] = static_cast<double>(taken_now - taken_at_start);
  return cost;
}

/// The world's side: sensing out, commands in.
int run_world(const FloorOptions& o) {
  namespace dds = swarm::dds;
  dds::Waker waker;
  dds::Inbox<swarm_dds::Command> commands(waker);
  dds::LivelinessWatch liveliness(o.robots);
  dds::Participant participant(o.domain, swarm::kWorldParticipantName, dds::world_participant_id(),
                               swarm::mission_participants(o.robots));
  std::vector<fdds::DataWriter*> sensing;
  for (int i = 0; i < o.robots; ++i) {
    sensing.push_back(participant.writer(participant.topic<swarm_dds::SensingPubSubType>(dds::sensing_topic(i)),
                                         "world_writer"));
  }
  participant.writer(participant.topic<swarm_dds::TickPubSubType>(dds::kTickTopic), "world_writer");
  auto* command_reader = participant.reader(participant.topic<swarm_dds::CommandPubSubType>(dds::kCommandTopic),
                                            "agent_reader", &commands);
  participant.reader(participant.topic<swarm_dds::RobotStatePubSubType>(dds::kRobotStateTopic),
                     dds::alive_reader_profile(o.robots), &liveliness);
  dds::Inbox<swarm_dds::Coverage> deltas(waker);
  fdds::DataReader* delta_reader = nullptr;
  fdds::DataWriter* bundle_writer = nullptr;
  if (o.relay) {
    delta_reader = participant.reader(participant.topic<swarm_dds::CoveragePubSubType>(dds::kCoverageTopic),
                                      "agent_reader", &deltas);
    bundle_writer = participant.writer(
        participant.topic<swarm_dds::CoverageBundlePubSubType>(dds::kCoverageRelayTopic), "world_writer");
  }
  participant.enable();

  const auto discovery_start = Clock::now();
  std::set<int> ready;
  std::uint64_t ready_announcements = 0;  // an agent repeats its own until the steps start
  poll_until(o.discovery_timeout_s, "the world lacks agents", [&] {
    for (const auto& c : commands.drain()) {
      if (c.sample.ready() && c.sample.robot_id() < o.robots) ready.insert(c.sample.robot_id());
      ready_announcements += c.sample.ready() ? 1 : 0;
    }
    if (dds::matched_writers(command_reader) < o.robots || static_cast<int>(ready.size()) < o.robots) return false;
    if (o.relay && (dds::matched_writers(delta_reader) < o.robots || dds::matched_readers(bundle_writer) < o.robots)) {
      return false;
    }
    for (auto* w : sensing) {
      if (dds::matched_readers(w) < 1) return false;
    }
    return true;
  });
  const double discovery_s = seconds_since(discovery_start);

  // Commands of the current step, by robot; a command of a later step cannot come
  // before this step's sensing, so one set per step suffices.
  std::vector<bool> got(static_cast<std::size_t>(o.robots), false);
  int missing = 0;
  std::uint32_t step = 0;
  auto drain = [&] {
    for (const auto& c : commands.drain()) {
      const int r = c.sample.robot_id();
      ready_announcements += c.sample.ready() ? 1 : 0;
      if (!c.sample.ready() && c.sample.step() == step && r < o.robots && !got[r]) {
        got[r] = true;
        --missing;
      }
    }
  };
  const auto world_taken = [&] { return commands.taken() + liveliness.taken() + deltas.taken(); };
  // The relay's deltas of the current exchange step.
  swarm_dds::CoverageBundle bundle;
  auto drain_deltas = [&] {
    for (auto& d : deltas.drain()) {
      if (d.sample.step() == step) bundle.deltas().push_back(std::move(d.sample));
    }
  };
  const dds::ProcessUsage usage_at_start = dds::ProcessUsage::now();
  const std::uint64_t taken_at_start = world_taken();
  const auto start = Clock::now();
  for (step = 0; step < static_cast<std::uint32_t>(o.steps); ++step) {
    std::fill(got.begin(), got.end(), false);
    missing = o.robots;
    for (int i = 0; i < o.robots; ++i) {
      swarm_dds::Sensing s = floor_sensing(i, o.robots, step, o.sensing_bytes);
      dds::write_or_throw(sensing[i], s, "a sensing sample");
    }
    if (o.relay && step % static_cast<std::uint32_t>(o.exchange_period) == 0) {
      bundle.step(step);
      bundle.deltas().clear();
      wait_until(waker, o.sample_timeout_s, "the deltas of step " + std::to_string(step), drain_deltas,
                 [&] { return static_cast<std::size_t>(o.robots) - bundle.deltas().size(); });
      dds::write_or_throw(bundle_writer, bundle, "a coverage bundle");
    }
    wait_until(waker, o.sample_timeout_s, "the commands of step " + std::to_string(step), drain,
               [&] { return static_cast<std::size_t>(missing); });
  }
  const double wall_s = seconds_since(start);
  auto cost = steps_cost(usage_at_start, taken_at_start, world_taken());
  // The end of the run, as a mission's: each agent answers the final frame.
  std::fill(got.begin(), got.end(), false);
  missing = o.robots;
  for (int i = 0; i < o.robots; ++i) {
    swarm_dds::Sensing s = floor_sensing(i, o.robots, step, o.sensing_bytes, dds::Phase::kFinished);
    dds::write_or_throw(sensing[i], s, "the final sensing sample");
  }
  wait_until(waker, o.sample_timeout_s, "the agents' last commands", drain, [&] { return static_cast<std::size_t>(missing); });

  cost["ready_announcements"] = static_cast<double>(ready_announcements);
  std::cout << nlohmann::json{{"steps", o.steps}, {"wall_s", wall_s}, {"steps_per_s", o.steps / wall_s},
                              {"discovery_s", discovery_s}}.dump()
            << std::endl;
  if (!o.stats_json.empty()) {
    dds::write_process_stats(o.stats_json, "world",
                             {{dds::kCommandTopic, commands.taken()},
                              {dds::kRobotStateTopic, liveliness.taken()},
                              {dds::kCoverageTopic, deltas.taken()}},
                             cost);
  }
  dds::exit_without_teardown(swarm::kExitOk);
}

/// An agent's side: its sensing in, the peers' states and deltas in and out, its command out.
int run_agent(const FloorOptions& o) {
  namespace dds = swarm::dds;
  dds::Waker waker;
  dds::Inbox<swarm_dds::Sensing> sensing(waker);
  dds::Inbox<swarm_dds::RobotState> states(waker);
  dds::Inbox<swarm_dds::Coverage> deltas(waker);
  dds::Inbox<swarm_dds::TargetReport> targets(waker);
  dds::Participant participant(o.domain, swarm::agent_participant_name(o.id), dds::agent_participant_id(o.id),
                               swarm::mission_participants(o.robots));
  auto* state_topic = participant.topic<swarm_dds::RobotStatePubSubType>(dds::kRobotStateTopic);
  auto* coverage_topic = participant.topic<swarm_dds::CoveragePubSubType>(dds::kCoverageTopic);
  auto* targets_topic = participant.topic<swarm_dds::TargetReportPubSubType>(dds::kTargetsTopic);
  auto* sensing_reader = participant.reader(participant.topic<swarm_dds::SensingPubSubType>(dds::sensing_topic(o.id)),
                                            "world_reader", &sensing);
  auto* state_reader = participant.reader(state_topic, dds::alive_reader_profile(o.robots), &states);
  dds::Inbox<swarm_dds::CoverageBundle> bundles(waker);
  // With the relay the deltas come from the world, bundled; the agents do not read each other's.
  auto* coverage_reader =
      o.relay ? participant.reader(participant.topic<swarm_dds::CoverageBundlePubSubType>(dds::kCoverageRelayTopic),
                                   "world_reader", &bundles)
              : participant.reader(coverage_topic, "agent_reader", &deltas);
  auto* targets_reader = participant.reader(targets_topic, "agent_reader", &targets);
  participant.writer(targets_topic, "agent_writer");
  auto* state_writer = participant.writer(state_topic, dds::alive_writer_profile(o.robots));
  auto* coverage_writer = participant.writer(coverage_topic, "agent_writer");
  auto* command_writer = participant.writer(participant.topic<swarm_dds::CommandPubSubType>(dds::kCommandTopic),
                                            "agent_writer");
  participant.enable();

  poll_until(o.discovery_timeout_s, "agent " + std::to_string(o.id) + " lacks peers", [&] {
    return dds::matched_writers(sensing_reader) >= 1 && dds::matched_readers(command_writer) >= 1 &&
           dds::matched_writers(state_reader) >= o.robots &&
           dds::matched_writers(coverage_reader) >= (o.relay ? 1 : o.robots) &&
           dds::matched_writers(targets_reader) >= o.robots;
  });
  swarm_dds::Command ready;
  ready.robot_id(static_cast<std::uint16_t>(o.id));
  ready.ready(true);

  std::atomic<bool> alive{true};
  std::thread liveliness;
  std::vector<swarm_dds::Sensing> pending;
  std::set<int> states_heard;
  std::vector<std::uint32_t> delta_step(static_cast<std::size_t>(o.robots), 0);
  std::vector<bool> delta_heard(static_cast<std::size_t>(o.robots), false);
  auto drain = [&] {
    for (auto& s : sensing.drain()) pending.push_back(std::move(s.sample));
    for (const auto& s : states.drain()) states_heard.insert(s.sample.robot_id());
    for (const auto& d : deltas.drain()) {
      const int r = d.sample.robot_id();
      if (r >= o.robots) continue;
      delta_step[r] = std::max(delta_step[r], d.sample.step());
      delta_heard[r] = true;
    }
    for (const auto& b : bundles.drain()) {
      for (const auto& d : b.sample.deltas()) {
        const int r = d.robot_id();
        if (r >= o.robots) continue;
        delta_step[r] = std::max(delta_step[r], d.step());
        delta_heard[r] = true;
      }
    }
    targets.drain();
  };
  const auto period = std::chrono::duration_cast<std::chrono::milliseconds>(
      std::chrono::duration<double>(swarm::robot_liveliness_for(o.robots).assert_s));
  const auto agent_taken = [&] {
    return sensing.taken() + states.taken() + deltas.taken() + bundles.taken() + targets.taken();
  };
  dds::ProcessUsage usage_at_start;
  std::uint64_t taken_at_start = 0;
  std::map<std::string, double> cost;
  std::uint32_t next = 0;  // the step whose sensing comes next
  auto last_ready = Clock::now() - dds::kReadyRepeatPeriod;
  while (true) {
    // The world starts once every agent said it is ready; say it again until it did.
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::duration<double>(o.discovery_timeout_s));
    auto has_frame = [&] {
      for (const auto& s : pending) {
        if (s.step() >= next) return true;
      }
      return false;
    };
    while (true) {
      const auto seen = waker.generation();
      drain();
      if (has_frame()) break;
      if (next == 0 && Clock::now() - last_ready >= dds::kReadyRepeatPeriod) {
        dds::write_or_throw(command_writer, ready, "the ready announcement");
        last_ready = Clock::now();
      }
      if (!waker.wait_after(seen, deadline) && Clock::now() >= deadline) {
        throw std::runtime_error("no sensing of step " + std::to_string(next));
      }
    }
    swarm_dds::Sensing frame;
    for (const auto& s : pending) {
      if (s.step() >= next && (frame.step() < next || s.step() < frame.step() || frame.live_robots().empty())) frame = s;
    }
    pending.clear();
    const std::uint32_t k = frame.step();
    next = k + 1;
    swarm_dds::Command command;
    command.robot_id(static_cast<std::uint16_t>(o.id));
    command.step(k);
    if (frame.phase() != static_cast<std::uint8_t>(dds::Phase::kRunning)) {
      cost = steps_cost(usage_at_start, taken_at_start, agent_taken());
      dds::write_or_throw(command_writer, command, "the last command");
      break;
    }
    if (k == 0) {
      usage_at_start = dds::ProcessUsage::now();
      taken_at_start = agent_taken() - 1;  // this step's sensing
      liveliness = std::thread([&] {
        while (alive) {
          state_writer->assert_liveliness();
          std::this_thread::sleep_for(period);
        }
      });
      swarm_dds::RobotState own;
      own.robot_id(static_cast<std::uint16_t>(o.id));
      dds::write_or_throw(state_writer, own, "the robot_state sample");
      wait_until(waker, o.sample_timeout_s, "the peers' states", drain,
                 [&] { return static_cast<std::size_t>(o.robots) - states_heard.size(); });
      participant.delete_reader(state_reader);  // as a lockstep agent does after step 0
    }
    if (k % static_cast<std::uint32_t>(o.exchange_period) == 0) {
      swarm_dds::Coverage delta = floor_delta(o.id, k, o.coverage_bytes);
      dds::write_or_throw(coverage_writer, delta, "a coverage delta");
      wait_until(waker, o.sample_timeout_s, "the peers' deltas of step " + std::to_string(k), drain, [&] {
        std::size_t left = 0;
        for (int p = 0; p < o.robots; ++p) left += p != o.id && (!delta_heard[p] || delta_step[p] < k) ? 1 : 0;
        return o.relay ? std::min<std::size_t>(left, 1) : left;  // a bundle is one sample
      });
    }
    dds::write_or_throw(command_writer, command, "a command");
  }
  alive = false;
  if (liveliness.joinable()) liveliness.join();
  if (!o.stats_json.empty()) {
    dds::write_process_stats(o.stats_json, "agent " + std::to_string(o.id),
                             {{dds::sensing_topic(o.id), sensing.taken()},
                              {dds::kRobotStateTopic, states.taken()},
                              {dds::kCoverageTopic, deltas.taken()},
                              {dds::kCoverageRelayTopic, bundles.taken()},
                              {dds::kTargetsTopic, targets.taken()}},
                             cost);
  }
  dds::exit_without_teardown(swarm::kExitOk);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"swarm_dds_floor: the lockstep's DDS traffic without the swarm logic (scripts/bench speed)"};
  FloorOptions o;
  app.add_option("--role", o.role, "world or agent")->required()->check(CLI::IsMember({"world", "agent"}));
  app.add_option("--id", o.id, "the agent's robot id (--role agent)")->check(CLI::NonNegativeNumber);
  app.add_option("--robots", o.robots, "agents of the run")->check(CLI::Range(1, kMaxRobots));
  app.add_option("--steps", o.steps, "steps to run")->check(CLI::Range(1, 10000000));
  app.add_option("--exchange-period", o.exchange_period, "steps between coverage exchanges")->check(CLI::Range(1, 100000));
  app.add_option("--domain", o.domain, "DDS domain")->check(CLI::Range(0, 232));
  app.add_option("--sensing-bytes", o.sensing_bytes, "mean CDR size of a sensing sample");
  app.add_option("--coverage-bytes", o.coverage_bytes, "mean CDR size of a coverage delta");
  app.add_option("--discovery-timeout", o.discovery_timeout_s, "s to wait for discovery")->check(CLI::PositiveNumber);
  app.add_option("--sample-timeout", o.sample_timeout_s, "s to wait for a step's samples")->check(CLI::PositiveNumber);
  app.add_option("--stats-json", o.stats_json, "write this process's samples taken and getrusage here");
  app.add_flag("--relay", o.relay, "coverage deltas through the world, bundled (swarm/coverage_relay)");
  app.add_option("--qos", o.qos, "XML profiles (default: $SWARM_QOS_FILE, else deploy/qos)");
  CLI11_PARSE(app, argc, argv);
  if (o.role == "agent" && (o.id < 0 || o.id >= o.robots)) {
    std::cerr << "swarm_dds_floor: --role agent needs --id in 0.." << o.robots - 1 << "\n";
    return swarm::kExitBadInput;
  }
  try {
    swarm::dds::load_profiles(swarm::dds::profiles_path(o.qos));
    swarm::dds::quiet_fastdds_log();
    return o.role == "world" ? run_world(o) : run_agent(o);
  } catch (const std::exception& e) {
    std::cerr << "swarm_dds_floor " << o.role << (o.role == "agent" ? " " + std::to_string(o.id) : "") << ": "
              << e.what() << "\n";
    return swarm::kExitError;
  }
}
