// Recording of a run (idl/proto/recording): written as the run goes, read back up to its
// last good frame, and replayed to the metrics of its summary.
#include <gtest/gtest.h>

#include <filesystem>
#include <cmath>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>

#include "deploy/inproc_driver.hpp"
#include "idl/proto/delimited.hpp"
#include "idl/proto/recording.hpp"
#include "idl/proto/scenario_loader.hpp"
#include "recording.pb.h"
#include "tests/unit/test_files.hpp"

namespace swarm {
namespace {

/// 4 robots on 15 x 12 m with a static and a moving obstacle, a target, and robot 1
/// killed at step 40: every kind of frame content.
MissionConfig busy_mission() {
  return default_scenario({"field { width: 15 height: 12 } robots { count: 4 } seed: 5",
                           "obstacle { id: 1 circle { centre { x: 5 y: 6 } radius: 1.2 } }",
                           "obstacle { id: 2 circle { centre { x: 11 y: 3 } radius: 0.4 } velocity { x: 0.1 y: 0.05 } }",
                           "target { id: 9 position { x: 12 y: 9 } body_radius: 0.1 }",
                           "failure { robot: 1 step: 40 }", "termination { max_steps: 4000 }"});
}

using test::file_bytes;
using test::record_run;
using test::temp_path;
using test::write_bytes;

class RecordingTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    path_ = new std::string(temp_path("run.pb"));
    summary_ = new RunSummary(record_run(busy_mission(), *path_, 1));
  }
  static void TearDownTestSuite() {
    std::filesystem::remove(*path_);
    delete path_;
    delete summary_;
  }
  static std::string* path_;
  static RunSummary* summary_;
};
std::string* RecordingTest::path_ = nullptr;
RunSummary* RecordingTest::summary_ = nullptr;

TEST_F(RecordingTest, ReplaysToTheSameSummary) {
  const Recording rec = read_recording(*path_);
  EXPECT_EQ(rec.warning, "");
  ASSERT_TRUE(rec.summary_json);
  EXPECT_EQ(*rec.summary_json, to_json(*summary_));
  EXPECT_EQ(rec.header.robots, 4);
  EXPECT_EQ(rec.header.free_cells, summary_->free_cells);
  EXPECT_FALSE(rec.header.blocked_cells.empty());
  ASSERT_EQ(rec.header.obstacles.size(), 2u);
  EXPECT_TRUE(rec.header.obstacles[1].moving);
  ASSERT_EQ(rec.steps.size(), static_cast<std::size_t>(summary_->steps) + 1);  // steps 0..end
  // The visits, applied frame by frame, give the summary's metrics and the covered
  // count of every frame.
  ReplayState replay(rec.header);
  for (const auto& step : rec.steps) {
    replay.apply(step);
    ASSERT_EQ(replay.covered_cells(), step.covered_cells) << "step " << step.step;
  }
  EXPECT_EQ(replay.covered_cells(), summary_->covered_cells);
  ASSERT_TRUE(summary_->steps_to_full_coverage);
  EXPECT_EQ(replay.full_coverage_step(), static_cast<Step>(*summary_->steps_to_full_coverage));
  EXPECT_DOUBLE_EQ(replay.recovered_rate_pct(), summary_->recovered_rate_pct);
  EXPECT_DOUBLE_EQ(replay.redundancy(), summary_->redundancy);
  // The failure, its changed partition and the detection are in the frames.
  int failures = 0, detections = 0, owner_maps = 0;
  for (const auto& step : rec.steps) {
    owner_maps += step.owner_runs.empty() ? 0 : 1;
    for (const auto& e : step.events) {
      failures += e.kind == RecordedEvent::Kind::kFailure ? 1 : 0;
      detections += e.kind == RecordedEvent::Kind::kDetection ? 1 : 0;
      if (e.kind == RecordedEvent::Kind::kFailure) {
        EXPECT_EQ(e.robot, 1);
        EXPECT_EQ(e.step, 40u);
        EXPECT_EQ(step.step, 40u);
        EXPECT_FALSE(step.robots[1].alive);
        EXPECT_EQ(step.robots[1].mode, AgentMode::kFailed);
      }
    }
  }
  EXPECT_EQ(failures, 1);
  EXPECT_EQ(detections, static_cast<int>(summary_->targets_detected.size()));
  EXPECT_EQ(owner_maps, 2);  // the first frame, and the hand-over at the failure
  // Poses are the world's: the moving obstacle moved, robots stayed in the field.
  EXPECT_NE(rec.steps.front().obstacles.front(), rec.steps.back().obstacles.front());
  for (const auto& r : rec.steps.back().robots) {
    EXPECT_GE(r.pose.position.x(), 0.0);
    EXPECT_LE(r.pose.position.x(), 15.0);
  }
}

TEST_F(RecordingTest, ACutRecordingIsReadUpToItsLastFrame) {
  const std::string bytes = file_bytes(*path_);
  const Recording full = read_recording(*path_);
  const std::string cut = temp_path("cut.pb");
  write_bytes(cut, bytes.substr(0, bytes.size() / 2));
  const Recording rec = read_recording(cut);
  EXPECT_NE(rec.warning.find("without a summary"), std::string::npos) << rec.warning;
  EXPECT_FALSE(rec.summary_json);
  ASSERT_GT(rec.steps.size(), 10u);
  ASSERT_LT(rec.steps.size(), full.steps.size());
  for (std::size_t i = 0; i < rec.steps.size(); ++i) {
    EXPECT_EQ(rec.steps[i].step, full.steps[i].step);
    EXPECT_EQ(rec.steps[i].visits, full.steps[i].visits);
  }
  std::filesystem::remove(cut);
}

TEST_F(RecordingTest, ACorruptFrameEndsTheReadingWithAWarning) {
  std::string bytes = file_bytes(*path_);
  const std::string bad = temp_path("bad.pb");
  // A frame length that claims a gigabyte in the middle of the file.
  const Recording full = read_recording(*path_);
  std::size_t middle = bytes.size() / 3;
  for (std::size_t i = 0; i < 5; ++i) bytes[middle + i] = static_cast<char>(0xff);
  write_bytes(bad, bytes);
  const Recording rec = read_recording(bad);
  EXPECT_NE(rec.warning.find("dropped the rest"), std::string::npos) << rec.warning;
  EXPECT_FALSE(rec.summary_json);
  EXPECT_GT(rec.steps.size(), 0u);
  EXPECT_LT(rec.steps.size(), full.steps.size());
  std::filesystem::remove(bad);
}

TEST_F(RecordingTest, ATailReadsAFileAsItGrows) {
  const std::string bytes = file_bytes(*path_);
  const std::string growing = temp_path("growing.pb");
  write_bytes(growing, "");
  RecordingTail tail(growing);
  Recording rec;
  std::size_t steps = 0;
  for (std::size_t written = 0; written < bytes.size();) {
    written = std::min(bytes.size(), written + 777);  // cuts frames anywhere
    write_bytes(growing, bytes.substr(0, written));
    steps += tail.poll(rec);
  }
  EXPECT_FALSE(tail.broken());
  EXPECT_EQ(steps, read_recording(*path_).steps.size());
  EXPECT_TRUE(rec.summary_json);
  std::filesystem::remove(growing);
}

TEST_F(RecordingTest, ATailGoesOnPastWhatItReadWhenTheFileIsWrittenAnew) {
  // A resumed world writes its recording again from step 0, with the same frames.
  const std::string bytes = file_bytes(*path_);
  const std::string again = temp_path("again.pb");
  write_bytes(again, bytes.substr(0, bytes.size() * 2 / 3));
  RecordingTail tail(again);
  Recording rec;
  const std::size_t first = tail.poll(rec);
  write_bytes(again, bytes.substr(0, bytes.size() / 3));  // cut back: the new writer started
  EXPECT_EQ(tail.poll(rec), 0u);
  write_bytes(again, bytes);
  const std::size_t rest = tail.poll(rec);
  EXPECT_FALSE(tail.broken()) << rec.warning;
  const Recording full = read_recording(*path_);
  EXPECT_EQ(first + rest, full.steps.size());
  ASSERT_EQ(rec.steps.size(), full.steps.size());
  for (std::size_t i = 0; i < rec.steps.size(); ++i) EXPECT_EQ(rec.steps[i].step, full.steps[i].step);
  std::filesystem::remove(again);
}

/// The recording at `path` with step frame `k` (0: the first step frame) changed by
/// `edit`, as bytes.
template <typename Edit>
std::string with_step_edited(const std::string& path, int k, Edit edit) {
  const std::string bytes = file_bytes(path);
  std::string out;
  std::uint64_t at = 0;
  recording::Frame frame;
  int step_frames = 0;
  while (read_delimited(bytes, at, frame, 1u << 26) == FrameRead::kOk) {
    if (frame.has_step() && step_frames++ == k) edit(*frame.mutable_step());
    append_delimited(out, frame);
    frame.Clear();
  }
  return out;
}

TEST_F(RecordingTest, HostileFramesEndTheReadingWithTheirReasonAndKeepWhatCameBefore) {
  struct Case {
    const char* why;
    std::function<void(recording::Step&)> edit;
  };
  const std::vector<Case> cases{
      {"unknown event", [](recording::Step& s) { s.add_events()->set_kind(static_cast<recording::Event::Kind>(99)); }},
      {"event of no robot", [](recording::Step& s) { s.add_events()->set_robot(4); }},
      {"not finite", [](recording::Step& s) { s.set_targets(0, std::nan("")); }},
      {"cut owner map", [](recording::Step& s) {
         s.add_owner_runs(0);
         s.add_owner_runs(1u << 30);  // a huge run: never expanded
       }},
      {"after step", [](recording::Step& s) { s.set_step(3); }},
      {"beyond any run", [](recording::Step& s) { s.set_step(3000000000u); }},
      {"visits cell", [](recording::Step& s) { s.add_visits(1u << 28); }},
      {"lists 5 robots", [](recording::Step& s) { *s.add_robots() = s.robots(0); }},
      {"unknown mode", [](recording::Step& s) { s.mutable_robots(0)->set_mode(9); }},
  };
  const std::size_t k = 10;
  for (const auto& c : cases) {
    const Recording rec = parse_recording(with_step_edited(*path_, static_cast<int>(k), c.edit), "edited");
    EXPECT_NE(rec.warning.find(c.why), std::string::npos) << c.why << ": " << rec.warning;
    EXPECT_EQ(rec.steps.size(), k) << c.why;
    EXPECT_FALSE(rec.summary_json) << c.why;
    ReplayState replay(rec.header);
    for (const auto& step : rec.steps) replay.apply(step);
    EXPECT_EQ(replay.current()->step, k - 1);
  }
}

TEST(Recording, EveryKStepsKeepsEveryVisitAndEvent) {
  const std::string path = temp_path("every.pb");
  const RunSummary s = record_run(busy_mission(), path, 25);
  const Recording rec = read_recording(path);
  EXPECT_EQ(rec.header.every, 25u);
  EXPECT_EQ(rec.steps.back().step, static_cast<Step>(s.steps));  // the last step is always written
  EXPECT_EQ(rec.steps.size(), static_cast<std::size_t>(s.steps / 25 + 1 + (s.steps % 25 != 0 ? 1 : 0)));
  ReplayState replay(rec.header);
  for (const auto& step : rec.steps) replay.apply(step);
  EXPECT_DOUBLE_EQ(replay.redundancy(), s.redundancy);
  EXPECT_EQ(replay.covered_cells(), s.covered_cells);
  std::filesystem::remove(path);
}

TEST(Recording, AFileThatIsNotARecordingIsRefusedByName) {
  const std::string path = temp_path("garbage.pb");
  write_bytes(path, "not a recording at all, just text");
  try {
    (void)read_recording(path);
    FAIL() << "no error";
  } catch (const RecordingError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)read_recording(temp_path("missing.pb")), RecordingError);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace swarm
