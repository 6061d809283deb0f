#include "idl/proto/command_journal.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "checkpoint.pb.h"

namespace swarm {
namespace {

constexpr std::uint32_t kFormatVersion = 1;
/// A frame larger than this is corrupt (a step of 1024 robots is about 25 KB).
constexpr std::uint32_t kMaxFrameBytes = 1u << 20;

std::string errno_text() { return std::strerror(errno); }

void append_frame(std::string& out, const checkpoint::Frame& frame) {
  std::string body;
  frame.SerializeToString(&body);
  google::protobuf::io::StringOutputStream stream(&out);
  google::protobuf::io::CodedOutputStream coded(&stream);
  coded.WriteVarint32(static_cast<std::uint32_t>(body.size()));
  coded.WriteRaw(body.data(), static_cast<int>(body.size()));
}

/// Why `step` cannot be the journal's next frame (empty if it can).
std::string check_step(const checkpoint::StepCommands& step, std::size_t expected, int robots) {
  if (!step.has_step() || step.step() != expected) {
    return "step " + std::to_string(step.step()) + " where step " + std::to_string(expected) + " was due";
  }
  for (const auto& c : step.commands()) {
    if (c.robot() >= static_cast<std::uint32_t>(robots)) return "robot " + std::to_string(c.robot()) + " out of range";
    if (!std::isfinite(c.vx()) || !std::isfinite(c.vy())) return "a velocity that is not finite";
  }
  for (std::uint32_t r : step.lost()) {
    if (r >= static_cast<std::uint32_t>(robots)) return "lost robot " + std::to_string(r) + " out of range";
  }
  for (const auto& r : step.returns()) {
    if (r.robot() >= static_cast<std::uint32_t>(robots)) return "returning robot " + std::to_string(r.robot()) + " out of range";
    if (r.back() <= expected) return "a return at step " + std::to_string(r.back()) + ", not after step " + std::to_string(expected);
  }
  return {};
}

void write_all(int fd, const std::string& data, const std::string& path) {
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw CheckpointError("checkpoint " + path + ": write failed: " + errno_text());
    done += static_cast<std::size_t>(n);
  }
}

}  // namespace

CommandJournal read_command_journal(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError("checkpoint " + path + ": cannot be read: " + errno_text());
  std::ostringstream text;
  text << in.rdbuf();
  const std::string data = text.str();

  google::protobuf::io::ArrayInputStream stream(data.data(), static_cast<int>(data.size()));
  google::protobuf::io::CodedInputStream coded(&stream);
  coded.SetTotalBytesLimit(static_cast<int>(std::min<std::size_t>(data.size() + 16, 1u << 30)));
  CommandJournal journal;
  auto next_frame = [&](checkpoint::Frame& frame) -> std::string {
    std::uint32_t size = 0;
    if (!coded.ReadVarint32(&size)) return "a cut frame length";
    if (size > kMaxFrameBytes) return "a frame of " + std::to_string(size) + " bytes";
    const auto limit = coded.PushLimit(static_cast<int>(size));
    const bool ok = frame.ParseFromCodedStream(&coded) && coded.ConsumedEntireMessage();
    coded.PopLimit(limit);
    return ok ? "" : "a cut or unreadable frame";
  };

  checkpoint::Frame frame;
  if (const std::string why = next_frame(frame); !why.empty() || !frame.has_header()) {
    throw CheckpointError("checkpoint " + path + ": no valid header (" + (why.empty() ? "first frame is a step" : why) +
                          "): not a swarm_world checkpoint");
  }
  const auto& header = frame.header();
  if (header.format_version() != kFormatVersion) {
    throw CheckpointError("checkpoint " + path + ": format version " + std::to_string(header.format_version()) +
                          ", this build reads version " + std::to_string(kFormatVersion));
  }
  if (header.robots() == 0 || header.robots() > 1024) {
    throw CheckpointError("checkpoint " + path + ": header names " + std::to_string(header.robots()) + " robots");
  }
  journal.mission = header.mission();
  journal.robots = static_cast<int>(header.robots());
  journal.good_bytes = static_cast<std::uint64_t>(coded.CurrentPosition());

  while (static_cast<std::uint64_t>(coded.CurrentPosition()) < data.size()) {
    frame.Clear();
    std::string why = next_frame(frame);
    if (why.empty() && !frame.has_step()) why = "a frame that is not a step";
    if (why.empty()) why = check_step(frame.step(), journal.steps.size(), journal.robots);
    if (!why.empty()) {
      journal.warning = "checkpoint " + path + ": read up to step " + std::to_string(journal.steps.size()) +
                        "; dropped " + std::to_string(data.size() - journal.good_bytes) + " bytes after it (" + why + ")";
      break;
    }
    JournalStep decided;
    decided.commands.resize(static_cast<std::size_t>(journal.robots));
    for (const auto& c : frame.step().commands()) decided.commands[c.robot()] = VelocityCommand{Vec2{c.vx(), c.vy()}};
    for (std::uint32_t r : frame.step().lost()) decided.lost.push_back(static_cast<RobotId>(r));
    if (frame.step().has_replicas_agree()) decided.replicas_agree = frame.step().replicas_agree();
    for (const auto& r : frame.step().returns()) decided.returns.emplace_back(static_cast<RobotId>(r.robot()), r.back());
    journal.steps.push_back(std::move(decided));
    journal.good_bytes = static_cast<std::uint64_t>(coded.CurrentPosition());
  }
  return journal;
}

CommandJournalWriter::CommandJournalWriter(const std::string& path, const std::string& mission, int robots)
    : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw CheckpointError("checkpoint " + path + ": cannot be written: " + errno_text());
  checkpoint::Frame frame;
  auto* header = frame.mutable_header();
  header->set_format_version(kFormatVersion);
  header->set_mission(mission);
  header->set_robots(static_cast<std::uint32_t>(robots));
  append_frame(pending_, frame);
  flush();
}

CommandJournalWriter::CommandJournalWriter(const std::string& path, const CommandJournal& read) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd_ < 0) throw CheckpointError("checkpoint " + path + ": cannot be written: " + errno_text());
  if (::ftruncate(fd_, static_cast<off_t>(read.good_bytes)) != 0 ||
      ::lseek(fd_, static_cast<off_t>(read.good_bytes), SEEK_SET) < 0) {
    const std::string why = errno_text();
    ::close(fd_);
    throw CheckpointError("checkpoint " + path + ": cannot drop its cut tail: " + why);
  }
}

CommandJournalWriter::~CommandJournalWriter() {
  try {
    flush();
  } catch (const CheckpointError&) {
    // Nothing to report to from a destructor; the last flush() the owner called counts.
  }
  if (fd_ >= 0) ::close(fd_);
}

void CommandJournalWriter::append(Step step, const JournalStep& decided) {
  const StepCommands& commands = decided.commands;
  checkpoint::Frame frame;
  auto* s = frame.mutable_step();
  s->set_step(step);
  for (RobotId r : decided.lost) s->add_lost(static_cast<std::uint32_t>(r));
  if (decided.replicas_agree) s->set_replicas_agree(*decided.replicas_agree);
  for (const auto& [robot, back] : decided.returns) {
    auto* r = s->add_returns();
    r->set_robot(robot);
    r->set_back(back);
  }
  for (std::size_t i = 0; i < commands.size(); ++i) {
    if (!commands[i]) continue;
    auto* c = s->add_commands();
    c->set_robot(static_cast<std::uint32_t>(i));
    c->set_vx(commands[i]->velocity.x());
    c->set_vy(commands[i]->velocity.y());
  }
  append_frame(pending_, frame);
}

void CommandJournalWriter::flush() {
  if (pending_.empty() || fd_ < 0) return;
  write_all(fd_, pending_, path_);
  pending_.clear();
}

}  // namespace swarm
