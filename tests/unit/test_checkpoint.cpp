// The world's checkpoint (command journal): round trip, a cut tail, bad files.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "idl/proto/command_journal.hpp"
#include "tests/unit/test_files.hpp"

namespace swarm {
namespace {

using test::temp_path;

JournalStep commands_of(double k) {
  JournalStep d;
  d.commands.resize(3);
  d.commands[0] = VelocityCommand{Vec2{0.1 * k, -0.2}};
  d.commands[2] = VelocityCommand{Vec2{0.0, 0.3 * k}};  // robot 1 sent none: it held still
  if (k == 2.0) d.lost = {1};                            // and was declared lost at step 2
  return d;
}

void expect_steps(const CommandJournal& j, std::size_t count) {
  ASSERT_EQ(j.steps.size(), count);
  for (std::size_t k = 0; k < count; ++k) {
    const JournalStep expected = commands_of(static_cast<double>(k));
    ASSERT_EQ(j.steps[k].commands.size(), 3u);
    EXPECT_EQ(j.steps[k].lost, expected.lost) << "step " << k;
    for (std::size_t r = 0; r < 3; ++r) {
      ASSERT_EQ(j.steps[k].commands[r].has_value(), expected.commands[r].has_value()) << "step " << k << " robot " << r;
      if (expected.commands[r]) {
        EXPECT_EQ(j.steps[k].commands[r]->velocity, expected.commands[r]->velocity);
      }
    }
  }
}

TEST(Checkpoint, RoundTripKeepsEveryCommandAndTheMission) {
  const std::string path = temp_path("roundtrip.ckpt");
  {
    CommandJournalWriter w(path, "--scenario small_5.pbtxt --seed 3", 3);
    for (Step k = 0; k < 5; ++k) w.append(k, commands_of(k));
    w.flush();
  }
  const CommandJournal j = read_command_journal(path);
  EXPECT_EQ(j.mission, "--scenario small_5.pbtxt --seed 3");
  EXPECT_EQ(j.robots, 3);
  EXPECT_TRUE(j.warning.empty()) << j.warning;
  expect_steps(j, 5);
  EXPECT_EQ(j.good_bytes, std::filesystem::file_size(path));
  std::filesystem::remove(path);
}

TEST(Checkpoint, ACutFileIsReadToItsLastFrameAndResumedFromThere) {
  const std::string path = temp_path("cut.ckpt");
  {
    CommandJournalWriter w(path, "m", 3);
    for (Step k = 0; k < 4; ++k) w.append(k, commands_of(k));
  }
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 3);  // killed mid-write
  CommandJournal j = read_command_journal(path);
  expect_steps(j, 3);
  EXPECT_NE(j.warning.find("read up to step 3"), std::string::npos) << j.warning;
  {
    CommandJournalWriter w(path, j);  // a resumed world goes on from step 3
    w.append(3, commands_of(3));
    w.append(4, commands_of(4));
  }
  j = read_command_journal(path);
  EXPECT_TRUE(j.warning.empty()) << j.warning;
  expect_steps(j, 5);
  std::filesystem::remove(path);
}

TEST(Checkpoint, AStepOutOfOrderEndsTheGoodPart) {
  const std::string path = temp_path("order.ckpt");
  {
    CommandJournalWriter w(path, "m", 3);
    w.append(0, commands_of(0));
    w.append(2, commands_of(2));  // step 1 missing
  }
  const CommandJournal j = read_command_journal(path);
  expect_steps(j, 1);
  EXPECT_NE(j.warning.find("step 2 where step 1 was due"), std::string::npos) << j.warning;
  std::filesystem::remove(path);
}

TEST(Checkpoint, FilesThatAreNoCheckpointAreRefusedWithTheirName) {
  const std::string path = temp_path("garbage.ckpt");
  {
    std::ofstream out(path, std::ios::binary);
    out << "progress 10 5.0 26\nthis is not a checkpoint";
  }
  try {
    read_command_journal(path);
    FAIL() << "garbage accepted";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  std::ofstream(path, std::ios::trunc).close();  // empty
  EXPECT_THROW(read_command_journal(path), CheckpointError);
  std::filesystem::remove(path);
  EXPECT_THROW(read_command_journal(path), CheckpointError);  // missing
}

}  // namespace
}  // namespace swarm
