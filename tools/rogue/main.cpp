// swarm_rogue: a test tool that tries to join a running secure mission (docs/security.md)
// as someone it should not be, and to speak for a robot that is not its own: without a
// certificate, with a foreign CA's, with an expired one, with robot 3's to write as
// robot 5, or as the observer. For a while it writes well-formed samples of that robot
// on the agents' topics and reads what it can. It prints as JSON what it managed:
// whether Fast DDS made its participant and writers, how many of the mission's readers
// matched them, what it sent and what it read. What the mission accepted of it is the
// mission's to say: its summary must equal the in-process run. Fast DDS logs to stdout
// too: the JSON is the last line.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "idl/dds/dds_node.hpp"
#include "idl/dds/security.hpp"
#include "idl/proto/mission_options.hpp"
#include "swarmPubSubTypes.h"

namespace {

using Clock = std::chrono::steady_clock;
namespace fdds = eprosima::fastdds::dds;

/// A sample of robot `robot` for each topic it writes: plausible, not broken, so that
/// only the question of who sent it decides.
struct ForgedSamples {
  swarm_dds::Coverage coverage;
  swarm_dds::RobotState state;
  swarm_dds::TargetReport target;
  swarm_dds::Command command;
};

ForgedSamples forged(int robot, std::uint32_t step) {
  ForgedSamples s;
  const auto id = static_cast<std::uint16_t>(robot);
  s.coverage.robot_id(id);
  s.coverage.step(step);
  s.coverage.x(1.0);
  s.coverage.y(1.0);
  swarm_dds::CellCount cell;
  cell.cell(0);
  cell.count(1);
  s.coverage.counts().push_back(cell);
  s.state.robot_id(id);
  s.state.step(step);
  s.state.x(1.0);
  s.state.y(1.0);
  s.target.reporter(id);
  s.target.target_id(0);
  s.target.step(step);
  s.target.x(1.0);
  s.target.y(1.0);
  s.command.robot_id(id);
  s.command.step(step);
  return s;
}

/// What the rogue tried on one topic.
struct Attempt {
  fdds::DataWriter* writer = nullptr;
  std::string refused;  // why Fast DDS did not make the writer
  std::uint64_t sent = 0;
};

template <class PubSub>
Attempt try_writer(swarm::dds::Participant& p, const std::string& topic, const std::string& profile) {
  Attempt a;
  try {
    a.writer = p.writer(p.topic<PubSub>(topic), profile);
  } catch (const std::exception& e) {
    a.refused = e.what();
  }
  return a;
}

/// Writes whether or not anyone matched, as an attacker would.
template <class T>
void write_sample(Attempt& a, T sample) {
  if (a.writer != nullptr && a.writer->write(&sample)) ++a.sent;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"swarm_rogue: try to join a secure mission and speak for a robot not one's own (a test tool)"};
  swarm::MissionOptions mission_options;
  mission_options.add_to(app);
  std::string security;
  std::string as = "swarm_rogue";
  bool unchecked = false;
  int speak_for = 0;
  double seconds = 10.0;
  app.add_option("--security", security, "the keystore or enclave folder to try with (none: no certificate)");
  app.add_option("--as", as, "the participant name, and so the enclave and partition, to use");
  app.add_flag("--unchecked", unchecked, "skip swarm-bc's own checks of the enclave, as an attacker would");
  app.add_option("--speak-for", speak_for, "the robot whose samples to write")->check(CLI::NonNegativeNumber);
  app.add_option("--seconds", seconds, "how long to try")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  spdlog::set_default_logger(spdlog::stderr_color_mt("rogue"));
  nlohmann::json out{{"as", as}, {"security", security.empty() ? "none" : security}, {"speak_for", speak_for}};
  try {
    const swarm::MissionConfig mission = mission_options.load();
    swarm::dds::quiet_fastdds_log();
    swarm::dds::load_profiles(swarm::dds::profiles_path());
    swarm::dds::set_security_keystore(security, !unchecked);
    swarm::dds::Waker waker;
    swarm::dds::Inbox<swarm_dds::Coverage> coverage_in(waker);
    swarm::dds::Inbox<swarm_dds::RobotState> state_in(waker);
    swarm::dds::Inbox<swarm_dds::Sensing> sensing_in(waker);
    std::unique_ptr<swarm::dds::Participant> participant;
    try {
      participant = std::make_unique<swarm::dds::Participant>(mission.lockstep.domain_id, as);
    } catch (const std::exception& e) {
      out["participant"] = std::string("refused: ") + e.what();
      std::cout << out.dump() << std::endl;
      return 0;
    }
    out["participant"] = "created";
    using namespace swarm_dds;
    const int robots = mission.robots.count;
    auto& p = *participant;
    std::map<std::string, Attempt> attempts;
    attempts[swarm::dds::kCoverageTopic] =
        try_writer<CoveragePubSubType>(p, swarm::dds::kCoverageTopic, "agent_writer");
    attempts[swarm::dds::kRobotStateTopic] =
        try_writer<RobotStatePubSubType>(p, swarm::dds::kRobotStateTopic, swarm::dds::alive_writer_profile(robots));
    attempts[swarm::dds::kTargetsTopic] =
        try_writer<TargetReportPubSubType>(p, swarm::dds::kTargetsTopic, "agent_writer");
    attempts[swarm::dds::kCommandTopic] = try_writer<CommandPubSubType>(p, swarm::dds::kCommandTopic, "agent_writer");
    std::map<std::string, fdds::DataReader*> readers;
    auto read = [&](const std::string& topic, auto* reader_made) { readers[topic] = reader_made; };
    try {
      read(swarm::dds::kCoverageTopic,
           p.reader(p.topic<CoveragePubSubType>(swarm::dds::kCoverageTopic), "agent_reader", &coverage_in));
      read(swarm::dds::kRobotStateTopic, p.reader(p.topic<RobotStatePubSubType>(swarm::dds::kRobotStateTopic),
                                                  swarm::dds::alive_reader_profile(robots), &state_in));
      read(swarm::dds::sensing_topic(speak_for),
           p.reader(p.topic<SensingPubSubType>(swarm::dds::sensing_topic(speak_for)), "world_reader", &sensing_in));
    } catch (const std::exception& e) {
      out["readers_refused"] = e.what();
    }
    const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
    std::uint32_t step = 1;
    while (Clock::now() < end) {
      const ForgedSamples s = forged(speak_for, step++);
      write_sample(attempts[swarm::dds::kCoverageTopic], s.coverage);
      write_sample(attempts[swarm::dds::kRobotStateTopic], s.state);
      write_sample(attempts[swarm::dds::kTargetsTopic], s.target);
      write_sample(attempts[swarm::dds::kCommandTopic], s.command);
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    // The rogue's own readers match its own writers: only the mission's count.
    auto own_reader = [&](const std::string& topic) { return readers.count(topic) > 0 && readers[topic] != nullptr; };
    auto own_writer = [&](const std::string& topic) {
      return attempts.count(topic) > 0 && attempts[topic].writer != nullptr;
    };
    nlohmann::json writers = nlohmann::json::object();
    for (auto& [topic, a] : attempts) {
      writers[topic] =
          a.writer == nullptr
              ? nlohmann::json{{"refused", a.refused}}
              : nlohmann::json{{"matched_readers", swarm::dds::matched_readers(a.writer) - (own_reader(topic) ? 1 : 0)},
                               {"sent", a.sent}};
    }
    out["writers"] = writers;
    auto from_mission = [&](auto& inbox) {
      std::uint64_t n = 0;
      for (const auto& r : inbox.drain()) n += p.owns(r.writer) ? 0 : 1;
      return n;
    };
    nlohmann::json got = nlohmann::json::object();
    got[swarm::dds::kCoverageTopic] = from_mission(coverage_in);
    got[swarm::dds::kRobotStateTopic] = from_mission(state_in);
    got[swarm::dds::sensing_topic(speak_for)] = from_mission(sensing_in);
    out["read"] = got;
    nlohmann::json matched = nlohmann::json::object();
    for (const auto& [topic, reader] : readers) {
      matched[topic] = reader ? swarm::dds::matched_writers(reader) - (own_writer(topic) ? 1 : 0) : 0;
    }
    out["matched_writers"] = matched;
    std::cout << out.dump() << std::endl;
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
