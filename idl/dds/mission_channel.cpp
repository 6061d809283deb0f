#include "idl/dds/mission_channel.hpp"

#include <spdlog/spdlog.h>

#include <random>
#include <thread>

namespace swarm::dds {
namespace {

/// Bumped whenever idl/dds/swarm.idl or the meaning of a topic changes.
constexpr int kWireProtocol = 2;

}  // namespace

std::string build_version() {
  return std::string("swarm-bc ") + SWARM_VERSION + " (wire " + std::to_string(kWireProtocol) + ")";
}

MissionPublisher::MissionPublisher(int domain, const std::string& scenario_bytes, const std::string& version)
    : participant_(domain, kLauncherParticipantName), inbox_(waker_) {
  mission_id_ = (static_cast<std::uint64_t>(std::random_device{}()) << 32) ^ std::random_device{}();
  participant_.reader(participant_.topic<swarm_dds::MissionAnswerPubSubType>(kMissionAnswerTopic), "agent_reader",
                      &inbox_);
  auto* writer =
      participant_.writer(participant_.topic<swarm_dds::MissionAnnouncementPubSubType>(kMissionTopic), "world_writer");
  swarm_dds::MissionAnnouncement sample;
  sample.mission_id(mission_id_);
  sample.version(version);
  sample.scenario(std::vector<std::uint8_t>(scenario_bytes.begin(), scenario_bytes.end()));
  if (!writer->write(&sample)) throw std::runtime_error("cannot write the mission on " + std::string(kMissionTopic));
}

MissionPublisher::~MissionPublisher() = default;

std::map<int, MissionAnswerSeen> MissionPublisher::answers() {
  for (const auto& r : inbox_.drain()) {
    const auto& a = r.sample;
    if (a.mission_id() != mission_id_) continue;  // an answer to an earlier launch
    answers_[a.robot_id()] = MissionAnswerSeen{a.version(), a.accepted(), a.reason()};
  }
  return answers_;
}

MissionInbox::MissionInbox(int domain, int robot)
    : robot_(robot), participant_(domain, awaiting_agent_participant_name(robot)), inbox_(waker_) {
  answers_ =
      participant_.writer(participant_.topic<swarm_dds::MissionAnswerPubSubType>(kMissionAnswerTopic), "agent_writer");
  participant_.reader(participant_.topic<swarm_dds::MissionAnnouncementPubSubType>(kMissionTopic), "world_reader",
                      &inbox_);
}

MissionInbox::~MissionInbox() = default;

std::optional<MissionOffer> MissionInbox::wait(std::chrono::milliseconds timeout, const std::atomic<bool>& stop) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!stop && std::chrono::steady_clock::now() < deadline) {
    const std::uint64_t seen = waker_.generation();
    auto got = inbox_.drain();
    if (!got.empty()) {
      // The newest announcement: a launcher started again after a failed start replaces it.
      const auto& a = got.back().sample;
      return MissionOffer{a.mission_id(), a.version(), std::string(a.scenario().begin(), a.scenario().end())};
    }
    waker_.wait_after(seen, deadline);
  }
  return std::nullopt;
}

void MissionInbox::answer(const MissionOffer& offer, bool accepted, const std::string& reason) {
  swarm_dds::MissionAnswer sample;
  sample.robot_id(static_cast<std::uint16_t>(robot_));
  sample.mission_id(offer.mission_id);
  sample.version(build_version());
  sample.accepted(accepted);
  sample.reason(reason);
  if (!answers_->write(&sample)) {
    spdlog::error("agent {}: cannot write its answer to the mission", robot_);
    return;
  }
  // The answer must reach the launcher before this participant is deleted.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (matched_readers(answers_) == 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  eprosima::fastrtps::Duration_t wait(1, 0);
  for (int i = 0;
       i < 4 && answers_->wait_for_acknowledgments(wait) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK; ++i) {
  }
}

}  // namespace swarm::dds
