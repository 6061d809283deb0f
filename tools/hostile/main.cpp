// swarm_hostile: a test tool that joins a running mission's DDS domain and publishes
// broken and forged samples on every topic the agents and the world read (non-finite
// numbers, ids out of range, oversized sequences, a robot's id from a writer not its own,
// steps from the future). Every one must be rejected and counted, none trusted: the
// summary's rejected_samples then equals `expected_rejections` printed here as JSON.
#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <thread>

#include "common/grid.hpp"
#include "idl/dds/dds_node.hpp"
#include "idl/proto/mission_options.hpp"
#include "swarmPubSubTypes.h"

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Broken or forged coverage deltas: each reaches every agent, or the world alone when it
/// relays the deltas.
std::vector<swarm_dds::Coverage> coverage_samples(int robots, std::uint32_t cells) {
  auto delta = [](int robot, std::uint32_t step) {
    swarm_dds::Coverage c;
    c.robot_id(static_cast<std::uint16_t>(robot));
    c.step(step);
    c.x(1.0);
    c.y(1.0);
    return c;
  };
  auto count = [](std::uint32_t cell) {
    swarm_dds::CellCount cc;
    cc.cell(cell);
    cc.count(1);
    return cc;
  };
  std::vector<swarm_dds::Coverage> out;
  out.push_back(delta(robots + 3, 20));  // id out of range
  out.push_back(delta(0, 20));
  out.back().x(kNaN);
  out.push_back(delta(0, 20));
  out.back().y(kInf);
  out.push_back(delta(0, 20));
  out.back().counts().push_back(count(cells + 5));  // cell out of range
  out.push_back(delta(0, 20));
  out.back().counts() = {count(3), count(2)};  // not increasing
  out.push_back(delta(0, 20));
  for (std::uint32_t c = 0; c <= cells; ++c) out.back().counts().push_back(count(c));  // oversized
  out.push_back(delta(0, 20));
  out.back().counts().push_back(count(0));  // well formed, but robot 0's id from this writer
  out.push_back(delta(1, 1000000000));  // from the future (and not robot 1's writer)
  return out;
}

std::vector<swarm_dds::TargetReport> target_samples(int robots) {
  auto report = [](int reporter, int target) {
    swarm_dds::TargetReport r;
    r.reporter(static_cast<std::uint16_t>(reporter));
    r.target_id(static_cast<std::uint16_t>(target));
    r.step(20);
    r.x(1.0);
    r.y(1.0);
    return r;
  };
  std::vector<swarm_dds::TargetReport> out;
  out.push_back(report(robots + 3, 7));  // reporter out of range
  out.push_back(report(0, 4242));        // no such target
  out.push_back(report(0, 7));
  out.back().x(kNaN);
  return out;
}

std::vector<swarm_dds::RobotState> state_samples(int robots) {
  auto state = [](int robot) {
    swarm_dds::RobotState s;
    s.robot_id(static_cast<std::uint16_t>(robot));
    s.step(0);
    s.x(1.0);
    s.y(1.0);
    return s;
  };
  std::vector<swarm_dds::RobotState> out;
  out.push_back(state(robots + 3));
  out.push_back(state(0));
  out.back().theta(kInf);
  out.push_back(state(0));
  out.back().mode(250);  // unknown mode
  out.push_back(state(0));  // a forged initial state of robot 0
  return out;
}

std::vector<swarm_dds::Command> command_samples(int robots) {
  auto command = [](int robot) {
    swarm_dds::Command c;
    c.robot_id(static_cast<std::uint16_t>(robot));
    c.step(20);
    return c;
  };
  std::vector<swarm_dds::Command> out;
  out.push_back(command(robots + 3));
  out.push_back(command(0));
  out.back().vx(kNaN);
  out.push_back(command(0));  // robot 0's id from this writer
  return out;
}

template <class T>
void send_all(eprosima::fastdds::dds::DataWriter* writer, std::vector<T> samples) {
  for (auto& s : samples) {
    writer->write(&s);
    // Spaced out, so that no reader's keep-last history drops one before it is taken.
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"swarm_hostile: publish broken and forged samples into a running mission (a test tool)"};
  swarm::MissionOptions mission_options;
  mission_options.add_to(app);
  double wait_s = 30.0;
  long long after_step = 0;
  app.add_option("--wait", wait_s, "seconds to wait for the mission's readers")->check(CLI::PositiveNumber);
  app.add_option("--after-step", after_step,
                 "send once the world's tick reports this step (at least 1; a robot's samples are trusted "
                 "only from its own agent's participant, even before its first one)")
      ->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);
  spdlog::set_default_logger(spdlog::stderr_color_mt("hostile"));
  try {
    const swarm::MissionConfig mission = mission_options.load();
    const int robots = mission.robots.count;
    const auto cells = static_cast<std::uint32_t>(swarm::Grid(mission.field, mission.grid_length()).cell_count());
    swarm::dds::quiet_fastdds_log();
    swarm::dds::load_profiles(swarm::dds::profiles_path());
    // The tick listener outlives the participant (declared before it).
    swarm::dds::Waker waker;
    swarm::dds::Inbox<swarm_dds::Tick> ticks(waker);
    swarm::dds::Participant participant(mission.lockstep.domain_id, "swarm_hostile");
    using namespace swarm_dds;
    auto* coverage = participant.writer(participant.topic<CoveragePubSubType>(swarm::dds::kCoverageTopic), "agent_writer");
    auto* targets = participant.writer(participant.topic<TargetReportPubSubType>(swarm::dds::kTargetsTopic), "agent_writer");
    auto* states = participant.writer(participant.topic<RobotStatePubSubType>(swarm::dds::kRobotStateTopic),
                                      "agent_alive_writer");
    auto* commands = participant.writer(participant.topic<CommandPubSubType>(swarm::dds::kCommandTopic), "agent_writer");
    participant.reader(participant.topic<TickPubSubType>(swarm::dds::kTickTopic), "world_reader", &ticks);
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(wait_s));
    // swarm/coverage: the world alone reads it when it relays the deltas (the lockstep
    // default), and checks who sent each; else every agent does.
    const int coverage_readers = mission.lockstep.coverage_relay ? 1 : robots;
    // robot_state: the world's reader; lockstep agents read it at step 0 only (they delete
    // their reader then, docs/deployment.md "The lockstep exchange").
    while (swarm::dds::matched_readers(coverage) < coverage_readers || swarm::dds::matched_readers(targets) < robots ||
           swarm::dds::matched_readers(states) < 1 || swarm::dds::matched_readers(commands) < 1) {
      if (Clock::now() > deadline) {
        spdlog::error("the mission's readers did not all match within {} s", wait_s);
        return 1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    // Wait for the world's tick of that step, and at least of step 1: by then every agent
    // has its peers' initial states and no robot_state reader left to count forged ones.
    for (long long step = -1; step < std::max(after_step, 1LL);) {
      for (const auto& t : ticks.drain()) step = std::max(step, static_cast<long long>(t.sample.step()));
      if (Clock::now() > deadline) {
        spdlog::error("the world's tick did not reach step {} within {} s", after_step, wait_s);
        return 1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    const auto c = coverage_samples(robots, cells);
    const auto t = target_samples(robots);
    const auto s = state_samples(robots);
    const auto k = command_samples(robots);
    send_all(coverage, c);
    send_all(targets, t);
    send_all(states, s);
    send_all(commands, k);
    // The forged robot_state samples come after step 0: only the world's liveliness watch
    // gets them, which keeps a robot's first writer and drops the rest uncounted.
    const std::size_t expected = c.size() * static_cast<std::size_t>(coverage_readers) +
                                 t.size() * static_cast<std::size_t>(robots) + k.size();
    std::cout << "{\"sent\": {\"coverage\": " << c.size() << ", \"targets\": " << t.size() << ", \"robot_state\": "
              << s.size() << ", \"command\": " << k.size() << "}, \"expected_rejections\": " << expected << "}"
              << std::endl;
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
